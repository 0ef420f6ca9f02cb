#pragma once
// Parameters of the simulated finger and hand (docs/plant_sim.md has the equations and the
// source of every default). Plain structs with in-class defaults; validate() names the field.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "digitus/common/fingers.hpp"

namespace digitus::plant_sim {

/// Hand orientation: the paper's three identification postures (section 3).
///   kPalmUp: palm normal points up; flexion lifts the fingers against gravity.
///   kPalmDown: palm normal points down; gravity helps flexion.
///   kPalmPerpendicular: "handshake" posture, thumb on top; gravity lies in the palm plane,
///     across the flexion plane of the fingers (no flexion torque) but in the thumb's
///     abduction plane.
enum class Posture { kPalmUp, kPalmDown, kPalmPerpendicular };

/// "palm_up" | "palm_down" | "palm_perpendicular".
std::string_view to_string(Posture p);
/// Inverse of to_string; throws ConfigError listing the allowed names.
Posture parse_posture(std::string_view name);

/// Which plane a DoF moves in; decides how the posture orients gravity.
enum class Motion { kFlexion, kAbduction };
std::string_view to_string(Motion m);
/// "flexion" | "abduction"; throws ConfigError listing the allowed names.
Motion parse_motion(std::string_view name);

/// One DoF: DC motor + gearbox + rod linkage + finger + encoder. SI units unless the name
/// says otherwise. The controlled/measured position is the gearbox output shaft angle theta
/// (degrees, 0 = open); the linkage maps it to the flexion angle phi.
struct FingerParams {
  // Supply (set hand-wide by HandParams; a standalone Finger uses these).
  double battery_v = 7.4;              ///< battery EMF, V (2S Li-ion/LiPo)
  double supply_resistance_ohm = 0.3;  ///< battery + wiring + H-bridge, ohm
  // DC motor (micro metal gearmotor class, docs/plant_sim.md).
  double resistance_ohm = 4.0;             ///< armature resistance R
  double inductance_h = 1.0e-3;            ///< armature inductance L (L/R = 0.25 ms)
  double torque_constant_nm_per_a = 5e-3;  ///< Kt
  double back_emf_v_s_per_rad = 5e-3;      ///< Ke (= Kt in SI for an ideal motor)
  double rotor_inertia_kg_m2 = 1e-7;       ///< rotor + first gear stage
  // Gearbox.
  double gear_ratio = 380.0;      ///< N, motor turns per output turn
  double gear_efficiency = 0.55;  ///< eta, forward and backward
  // Linkage: dphi/dtheta = 1 + eps cos(pi (theta - min) / (max - min)).
  double linkage_nonlinearity = 0.3;  ///< eps in [0, 0.9]; 0 = phi equals theta
  // Finger (the moving phalanges as one rigid body about the joint).
  Motion motion = Motion::kFlexion;
  double mass_kg = 0.020;                ///< moving mass
  double com_distance_m = 0.040;         ///< joint to centre of mass
  double finger_inertia_kg_m2 = 4.3e-5;  ///< about the joint
  double viscous_nm_s_per_rad = 0.01;    ///< at the output shaft
  double coulomb_nm = 0.06;              ///< sliding friction at the output shaft
  double static_nm = 0.08;               ///< stiction (break-away) at the output shaft, >= coulomb
  double min_deg = 0.0;                  ///< end stop, shaft angle
  double max_deg = 110.0;                ///< end stop, shaft angle
  // Encoder on the output shaft (paper fig. 3: 250 counts = 360 deg).
  int counts_per_turn = 250;
  double noise_deg = 0.0;  ///< std. dev. of angle noise before quantization (seeded)
  // Integration.
  double step_s = 1e-4;  ///< internal fixed step (<= 1 ms)

  /// Throws ConfigError naming the first field out of range and the allowed range.
  void validate() const;
};

/// Field-wise equality (used to check the shipped YAML against the embedded defaults).
bool operator==(const FingerParams& a, const FingerParams& b);
inline bool operator!=(const FingerParams& a, const FingerParams& b) { return !(a == b); }

/// DoF ids and names: the common table (digitus/common/fingers.hpp).
inline constexpr std::size_t kNumFingers = kFingerCount;
using digitus::finger_id;
using digitus::kFingerNames;

/// Six DoF sharing one supply. Hand-wide values override the fingers' supply and step fields.
struct HandParams {
  std::array<FingerParams, kNumFingers> fingers{};
  double battery_v = 7.4;
  double supply_resistance_ohm = 0.3;  ///< per finger channel (fingers do not share a sag)
  double step_s = 1e-4;
  Posture posture = Posture::kPalmPerpendicular;

  /// Validates the hand fields and every finger (errors name fingers.<name>.<field>).
  void validate() const;
  /// Finger i as the Hand simulates it: its own parameters with the hand's supply (battery,
  /// channel resistance) and integration step. Offline runs use this too, so that they
  /// simulate the very finger the plant node does.
  [[nodiscard]] FingerParams finger(std::size_t i) const;
};
bool operator==(const HandParams& a, const HandParams& b);

/// The embedded defaults (identical to plant_sim/config/hand_default.yaml).
HandParams default_hand_params();
/// The PSYONIC Ability Hand as a parameter set (digitus-hand-emulator; docs/hardware.md):
/// gear ratios from its ICD (649:1 thumb flexor and the four digits, 162.45:1 thumb rotator),
/// the position resolution of its API (150/32767 deg: 78641 counts per turn); the rest are
/// documented estimates (plant_sim/config/hand_ability.yaml), not measurements.
HandParams ability_hand_params();

/// YAML file -> defaults overridden by the file's keys; validated. Unknown keys, wrong types
/// and out-of-range values throw ConfigError naming file, line and key; a missing or
/// unparsable file throws FileError.
HandParams load_hand_params(const std::string& yaml_path);
/// Same as load_hand_params for YAML text; `where` names the source in messages.
HandParams parse_hand_params(const std::string& yaml_text, const std::string& where = "yaml");
/// Every field as YAML, in the layout load_hand_params reads.
std::string to_yaml(const HandParams& p);

}  // namespace digitus::plant_sim
