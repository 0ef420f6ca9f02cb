#pragma once
// The launcher's monitor: a bus participant that reads NodeStatus, GatewayStatus, FingerState,
// TrajectoryWindow, MotorCommand, Actuation and GraspIntent and turns them into the run report
// (docs/launch.md, issue 5):
//   fingers[name]: iae, rmse, max_abs_error (controller::compute_metrics over the ticks where
//                  w(k) = window{k}[0], y(k) = FingerState{k}, u(k) = Actuation{k}[f] are all
//                  known), energy_j (plant log), deadline_misses, safe_transitions
//   nodes[name]:   step_us p50/p99 (last NodeStatus), restarts (supervisor)
//   latency_us:    intent_to_command, intent_to_motion, state_to_actuation (p50/p99)
// Callbacks run on DDS threads and only append to a store under a mutex (the monitor is not
// on any control path); report() is called once, at the end.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/bus/participant.hpp"
#include "digitus/launch/plant_log.hpp"
#include "digitus/launch/stall_watch.hpp"
#include "digitus/launch/supervisor.hpp"

namespace digitus::launch {

/// One encoder count of the finger: 250 counts per output turn, 360 / 250 = 1.44 deg
/// (plant_sim's encoder, the paper's finger). The smallest change of position a FingerState
/// can show, so intent_to_motion ends at the first FingerState of a finger that has moved by
/// at least this much since the intent arrived.
inline constexpr double kEncoderCountDeg = 360.0 / 250.0;

/// Ticks from a finger's first command that are its loop's start-up (participants still
/// matching): deadline misses there are reported apart, as deadline_misses_at_start.
inline constexpr std::uint64_t kStartupTicks = 10;

struct MonitorOptions {
  double ts = 0.01;  ///< sample time for the integrals (the windows' dt wins when present)
  /// A window differing from the previous plan by more than this (deg) is a replan.
  double replan_tolerance_deg = 1e-6;
  /// intent_to_motion: a finger has moved once it is this far (deg) from where it was.
  double motion_threshold_deg = kEncoderCountDeg;
  /// Receive-time clock in ns (default node::now_ns, CLOCK_MONOTONIC); tests inject their own.
  std::function<std::uint64_t()> clock;
};

/// Percentiles of a sample set (nearest rank); count 0 gives nulls in JSON.
struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
  std::size_t count = 0;
};
Percentiles percentiles(std::vector<double> v);

class Monitor {
 public:
  /// Creates the readers on `participant` (which must outlive the monitor).
  Monitor(bus::Participant& participant, MonitorOptions options = {});
  ~Monitor();
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  /// The report. `plant` (may be null) gives energy_j, and the tracking metrics of a finger
  /// the bus showed nothing of. `stalls` (may be null): the machine's stalls (StallWatch);
  /// the misses and SAFE transitions they explain are counted apart too
  /// (deadline_misses_in_stalls, safe_transitions_in_stalls; docs/launch.md).
  nlohmann::json report(const std::vector<NodeReport>& nodes,
                        const std::map<std::string, FingerTrace>* plant,
                        const std::vector<Stall>* stalls = nullptr) const;

  /// From now on samples are ignored: the report covers the run up to here. The launcher
  /// calls it when it starts stopping the nodes, so that their shutdown (controllers gone
  /// before the plant, states gone before the controllers) is not counted as deadline misses.
  void freeze();

  /// Samples received so far (all topics), for progress lines.
  std::uint64_t samples() const;

 private:
  struct Store;
  MonitorOptions options_;
  std::unique_ptr<Store> store_;
  struct Readers;
  std::unique_ptr<Readers> readers_;
};

/// The report as a plain-text table (fingers, nodes, latencies).
std::string format_table(const nlohmann::json& report);

/// The critical fingers (names; empty: every finger with states in the report) that never
/// became ACTIVE or ended the run SAFE, each as "name: why". digitus-launch exits non-zero
/// when this is not empty.
std::vector<std::string> critical_failures(const nlohmann::json& report,
                                           const std::vector<std::string>& critical);

}  // namespace digitus::launch
