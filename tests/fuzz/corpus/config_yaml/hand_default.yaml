# Digitus simulated hand: the embedded defaults (digitus::plant_sim::default_hand_params()).
# A test checks that this file and the defaults agree (regenerate the body with
# `digitus_plant_prbs --dump-params`). Units and sources: docs/plant_sim.md.
# Hand-wide: battery EMF (V), per-channel supply resistance (ohm), integration step (s),
# posture (palm_up | palm_down | palm_perpendicular).
# Per DoF (thumb, index, middle, ring, little, thumb_abduction): motor, gearbox, linkage,
# finger and encoder; any subset of keys may be given, the rest keep their defaults.
battery_v: 7.4  # V
supply_resistance_ohm: 0.3  # ohm
step_s: 0.0001  # s
posture: palm_perpendicular
fingers:
  thumb:
    motion: flexion
    resistance_ohm: 4  # ohm
    inductance_h: 0.001  # H
    torque_constant_nm_per_a: 0.005  # N m/A
    back_emf_v_s_per_rad: 0.005  # V s/rad
    rotor_inertia_kg_m2: 1e-07  # kg m^2
    gear_ratio: 380
    gear_efficiency: 0.55
    linkage_nonlinearity: 0.3
    mass_kg: 0.025  # kg
    com_distance_m: 0.03  # m
    finger_inertia_kg_m2: 3e-05  # kg m^2
    viscous_nm_s_per_rad: 0.01  # N m s/rad
    coulomb_nm: 0.06  # N m
    static_nm: 0.08  # N m
    min_deg: 0  # deg
    max_deg: 90  # deg
    noise_deg: 0  # deg
    counts_per_turn: 250
  index:
    motion: flexion
    resistance_ohm: 4  # ohm
    inductance_h: 0.001  # H
    torque_constant_nm_per_a: 0.005  # N m/A
    back_emf_v_s_per_rad: 0.005  # V s/rad
    rotor_inertia_kg_m2: 1e-07  # kg m^2
    gear_ratio: 380
    gear_efficiency: 0.55
    linkage_nonlinearity: 0.3
    mass_kg: 0.02  # kg
    com_distance_m: 0.04  # m
    finger_inertia_kg_m2: 4.3e-05  # kg m^2
    viscous_nm_s_per_rad: 0.01  # N m s/rad
    coulomb_nm: 0.06  # N m
    static_nm: 0.08  # N m
    min_deg: 0  # deg
    max_deg: 110  # deg
    noise_deg: 0  # deg
    counts_per_turn: 250
  middle:
    motion: flexion
    resistance_ohm: 4  # ohm
    inductance_h: 0.001  # H
    torque_constant_nm_per_a: 0.005  # N m/A
    back_emf_v_s_per_rad: 0.005  # V s/rad
    rotor_inertia_kg_m2: 1e-07  # kg m^2
    gear_ratio: 380
    gear_efficiency: 0.55
    linkage_nonlinearity: 0.3
    mass_kg: 0.022  # kg
    com_distance_m: 0.045  # m
    finger_inertia_kg_m2: 5.9e-05  # kg m^2
    viscous_nm_s_per_rad: 0.01  # N m s/rad
    coulomb_nm: 0.06  # N m
    static_nm: 0.08  # N m
    min_deg: 0  # deg
    max_deg: 110  # deg
    noise_deg: 0  # deg
    counts_per_turn: 250
  ring:
    motion: flexion
    resistance_ohm: 4  # ohm
    inductance_h: 0.001  # H
    torque_constant_nm_per_a: 0.005  # N m/A
    back_emf_v_s_per_rad: 0.005  # V s/rad
    rotor_inertia_kg_m2: 1e-07  # kg m^2
    gear_ratio: 380
    gear_efficiency: 0.55
    linkage_nonlinearity: 0.3
    mass_kg: 0.02  # kg
    com_distance_m: 0.042  # m
    finger_inertia_kg_m2: 4.7e-05  # kg m^2
    viscous_nm_s_per_rad: 0.01  # N m s/rad
    coulomb_nm: 0.06  # N m
    static_nm: 0.08  # N m
    min_deg: 0  # deg
    max_deg: 110  # deg
    noise_deg: 0  # deg
    counts_per_turn: 250
  little:
    motion: flexion
    resistance_ohm: 4  # ohm
    inductance_h: 0.001  # H
    torque_constant_nm_per_a: 0.005  # N m/A
    back_emf_v_s_per_rad: 0.005  # V s/rad
    rotor_inertia_kg_m2: 1e-07  # kg m^2
    gear_ratio: 380
    gear_efficiency: 0.55
    linkage_nonlinearity: 0.3
    mass_kg: 0.015  # kg
    com_distance_m: 0.032  # m
    finger_inertia_kg_m2: 2e-05  # kg m^2
    viscous_nm_s_per_rad: 0.01  # N m s/rad
    coulomb_nm: 0.06  # N m
    static_nm: 0.08  # N m
    min_deg: 0  # deg
    max_deg: 100  # deg
    noise_deg: 0  # deg
    counts_per_turn: 250
  thumb_abduction:
    motion: abduction
    resistance_ohm: 4  # ohm
    inductance_h: 0.001  # H
    torque_constant_nm_per_a: 0.005  # N m/A
    back_emf_v_s_per_rad: 0.005  # V s/rad
    rotor_inertia_kg_m2: 1e-07  # kg m^2
    gear_ratio: 380
    gear_efficiency: 0.55
    linkage_nonlinearity: 0.3
    mass_kg: 0.035  # kg
    com_distance_m: 0.035  # m
    finger_inertia_kg_m2: 5.7e-05  # kg m^2
    viscous_nm_s_per_rad: 0.01  # N m s/rad
    coulomb_nm: 0.06  # N m
    static_nm: 0.08  # N m
    min_deg: 0  # deg
    max_deg: 90  # deg
    noise_deg: 0  # deg
    counts_per_turn: 250
