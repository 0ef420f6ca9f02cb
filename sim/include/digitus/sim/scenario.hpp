#pragma once
// Closed-loop test scenarios: a set-point profile, a posture, disturbances and plant changes.
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "digitus/plant_sim/params.hpp"
#include "digitus/trajectory/setpoints.hpp"

namespace digitus::sim {

/// Piecewise-linear set point through (time s, angle deg) breakpoints; held outside them.
/// The trajectory node replays the same breakpoints (`--setpoints`) with the same function.
using Profile = trajectory::Breakpoints;

struct Scenario {
  std::string name;
  std::string description;
  double ts = 0.01;        ///< controller sample time, s
  double duration = 16.0;  ///< s
  plant_sim::Posture posture = plant_sim::Posture::kPalmPerpendicular;
  Profile reference;
  double load_time = std::numeric_limits<double>::infinity();  ///< s, when the load appears
  double load_nm = 0.0;       ///< constant external torque at the shaft from load_time on
  double mass_scale = 1.0;    ///< plant change against the model (heavier finger)
  double friction_scale = 1.0;
  double noise_deg = 0.0;     ///< encoder-angle noise (std. dev., before quantization)
  double move_threshold = 1.0;  ///< deg: y "starts moving" past this (lead metric)

  /// Number of controller ticks: k = 0 .. ticks() - 1 at t = k ts.
  [[nodiscard]] int ticks() const;
  /// The plant parameters this scenario asks for, derived from `base`.
  [[nodiscard]] plant_sim::FingerParams plant_params(const plant_sim::FingerParams& base) const;
};

/// The paper's test (section 4.2): from rest; the set point ramps 0 -> 100 deg from 2.5 s to
/// 3.5 s, holds, ramps 100 -> 0 from 13.4 s to 14.4 s; Ts = 10 ms; 16 s; palm perpendicular.
Scenario seed_ramp();

/// Known names: seed-ramp, seed-ramp-palm-up, seed-ramp-palm-down, load-disturbance,
/// model-mismatch, noise. Throws ConfigError listing them.
Scenario make_scenario(const std::string& name);
std::vector<std::string> scenario_names();

}  // namespace digitus::sim
