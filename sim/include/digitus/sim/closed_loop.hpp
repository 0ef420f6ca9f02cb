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

/// Figures of one phase of a run (Scenario::phases).
struct PhaseMetrics {
  std::string name;
  double t0 = 0, t1 = 0;  ///< s
  int ticks = 0;
  double iae = 0;          ///< sum |w - y| Ts over the phase's ticks (measured angle), deg s
  double energy_j = 0;     ///< energy drawn from the battery while the phase's duties act, J
  double mean_abs_du = 0;  ///< mean |u(k) - u(k-1)| (u(-1) = 0), % per tick
  double u_mean = 0;       ///< mean duty, %
  double u_max_dev = 0;    ///< max |u - u_mean|, %: the amplitude of a limit cycle
};

struct RunResult {
  std::string controller;
  std::vector<double> t, w, y, u, current;  ///< per tick; y is the measured (encoder) angle
  /// Energy drawn from the battery over [k Ts, (k+1) Ts), while u(k) acts; sums to energy_j.
  std::vector<double> energy_tick;
  std::vector<double> y_true;               ///< the true shaft angle (not seen by the controller)
  double energy_j = 0;
  controller::RunMetrics metrics;           ///< on the measured angle, as a lab would measure
  controller::RunMetrics metrics_true;      ///< on the true angle
  std::vector<PhaseMetrics> phases;         ///< per Scenario::phases, on the measured angle
  PhaseMetrics steady_hold;                 ///< over Scenario::steady_hold (ticks 0 if none)
  nlohmann::json design;  ///< the controller's describe()
};

/// Runs one controller of `kind`, designed on `model`, against the finger with `base` params.
RunResult run_closed_loop(const Scenario& sc, controller::ControllerKind kind,
                          const controller::CarimaModel& model,
                          const controller::ControllerConfig& config,
                          const plant_sim::FingerParams& base, const RunOptions& opt = {});

/// The per-phase figures of a run of `sc` (what run_closed_loop stores in RunResult::phases).
std::vector<PhaseMetrics> phase_metrics(const Scenario& sc, const RunResult& r);
/// The same figures over the ticks [round(p.t0 / ts), round(p.t1 / ts)) of a run.
PhaseMetrics window_metrics(const Phase& p, double ts, const RunResult& r);
nlohmann::json to_json(const PhaseMetrics& m);

/// What the finger's encoder reads at shaft angle `deg` (its quantization, no noise): e.g.
/// where a controller sees an end stop.
double encoder_reading(const plant_sim::FingerParams& p, double deg);

/// The linear model the plant's physics gives (integrator + lag, ZOH at ts), for GPC design
/// before identification: plant_sim::Finger::linear_approx() discretised.
controller::CarimaModel plant_linear_model(const plant_sim::FingerParams& p,
                                           plant_sim::Posture posture, double ts);

}  // namespace digitus::sim
