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

/// A named part of a scenario, [t0, t1) in seconds (the last phase includes the end).
struct Phase {
  std::string name;
  double t0 = 0.0, t1 = 0.0;
};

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
  /// Consecutive phases from 0 to duration, for the per-phase metrics (the seed ramp's: rest,
  /// ramp up, hold, ramp down, rest).
  std::vector<Phase> phases;
  /// The settled part of the hold, where a limit cycle shows: after the rise has settled and
  /// before a 20-sample preview sees the next ramp (seed ramp: [4.5, 13.0) s); t1 <= t0: none.
  Phase steady_hold;

  /// Number of controller ticks: k = 0 .. ticks() - 1 at t = k ts.
  [[nodiscard]] int ticks() const;
  /// Tick ranges [first, last) of the phases: first = round(t0 / ts); the last phase ends at
  /// ticks(). Throws ConfigError when the phases do not tile [0, duration] in order.
  [[nodiscard]] std::vector<std::pair<int, int>> phase_ticks() const;
  /// The plant parameters this scenario asks for, derived from `base`.
  [[nodiscard]] plant_sim::FingerParams plant_params(const plant_sim::FingerParams& base) const;
};

/// The paper's test (section 4.2): from rest; the set point ramps 0 -> 100 deg from 2.5 s to
/// 3.5 s, holds, ramps 100 -> 0 from 13.4 s to 14.4 s; Ts = 10 ms; 16 s; palm perpendicular.
/// Phases: rest_start [0, 2.5), ramp_up [2.5, 3.5), hold [3.5, 13.4), ramp_down [13.4, 14.4),
/// rest_end [14.4, 16]; steady_hold [4.5, 13.0).
Scenario seed_ramp();

/// Known names: seed-ramp, seed-ramp-palm-up, seed-ramp-palm-down, load-disturbance,
/// model-mismatch, noise. Throws ConfigError listing them.
Scenario make_scenario(const std::string& name);
std::vector<std::string> scenario_names();

}  // namespace digitus::sim
