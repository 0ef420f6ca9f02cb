#pragma once
// The offline closed loop, with the timing of the distributed stack (docs/architecture.md,
// "Control timing"): at tick k the plant is sampled, y(k); the controller computes u(k) from
// y(k) and the window w(k), w(k+1), ..., w(k+P); the plant holds u(k) over [k Ts, (k+1) Ts).
// With RunOptions::gateway_limits the gateway's rules shape u(k) first, as in the stack.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/controller/duty_rules.hpp"
#include "digitus/controller/finger_controller.hpp"
#include "digitus/controller/metrics.hpp"
#include "digitus/plant_sim/finger.hpp"
#include "digitus/sim/scenario.hpp"

namespace digitus::sim {

struct RunOptions {
  int window = 20;                 ///< future set points after w(k) handed to the controller
  std::uint64_t seed = 1;          ///< plant noise seed
  /// The gateway's duty rules between controller and plant (clamp, rate limit, joint guard),
  /// the applied duty fed back to the controller as the finger node does; none: u straight in.
  std::optional<controller::DutyLimits> gateway_limits;
};

struct RunResult {
  std::string controller;
  std::vector<double> t, w, y, u, current;  ///< per tick; y is the measured (encoder) angle
  std::vector<double> y_true;               ///< the true shaft angle (not seen by the controller)
  double energy_j = 0;
  controller::RunMetrics metrics;           ///< on the measured angle, as a lab would measure
  controller::RunMetrics metrics_true;      ///< on the true angle
  nlohmann::json design;  ///< the controller's describe()
};

/// Runs one controller of `kind`, designed on `model`, against the finger with `base` params.
RunResult run_closed_loop(const Scenario& sc, controller::ControllerKind kind,
                          const controller::CarimaModel& model,
                          const controller::ControllerConfig& config,
                          const plant_sim::FingerParams& base, const RunOptions& opt = {});

/// The linear model the plant's physics gives (integrator + lag, ZOH at ts), for GPC design
/// before identification: plant_sim::Finger::linear_approx() discretised.
controller::CarimaModel plant_linear_model(const plant_sim::FingerParams& p,
                                           plant_sim::Posture posture, double ts);

}  // namespace digitus::sim
