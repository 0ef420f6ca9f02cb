# The PSYONIC Ability Hand as a plant_sim parameter set: digitus::plant_sim::ability_hand_params()
# (a test checks that this file and the function agree). Keys not given keep the defaults of
# hand_default.yaml. Sources: gear ratios from PSYONIC's ICD (../shared/hardware/
# ability-hand-uart.md); counts_per_turn = 360 / (150 / 32767 deg), the API's position unit;
# the motor constants are estimates (docs/hardware.md), not measurements.
fingers:
  thumb: {gear_ratio: 649, torque_constant_nm_per_a: 0.003, back_emf_v_s_per_rad: 0.003, counts_per_turn: 78641}
  index: {gear_ratio: 649, torque_constant_nm_per_a: 0.003, back_emf_v_s_per_rad: 0.003, counts_per_turn: 78641}
  middle: {gear_ratio: 649, torque_constant_nm_per_a: 0.003, back_emf_v_s_per_rad: 0.003, counts_per_turn: 78641}
  ring: {gear_ratio: 649, torque_constant_nm_per_a: 0.003, back_emf_v_s_per_rad: 0.003, counts_per_turn: 78641}
  little: {gear_ratio: 649, torque_constant_nm_per_a: 0.003, back_emf_v_s_per_rad: 0.003, counts_per_turn: 78641}
  thumb_abduction: {gear_ratio: 162.45, torque_constant_nm_per_a: 0.012, back_emf_v_s_per_rad: 0.012, counts_per_turn: 78641}
