#pragma once
// The `digitus-trajectory` node's behaviour (docs/trajectory-node.md): on every SimClock{k}
// of the plant it runs trajectory::TrajectoryGenerator for tick k and publishes, per finger, a
// TrajectoryWindow{tick k, dt, w(k) .. w(k+n-1)}. GraspIntent (latest) and FingerState (per
// finger, for replanning from the measured state) are fed in before the tick. Unit-tested over
// the fake bus.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "digitus/bus/participant.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"
#include "digitus/trajectory/generator.hpp"

namespace digitus::trajectory_node {

/// Node settings (command line; the generator has its own YAML, trajectory.yaml).
struct TrajectoryNodeConfig {
  std::vector<std::uint8_t> fingers = {0, 1, 2, 3, 4, 5};  ///< windows published for these
  double status_period_s = 0.5;
  std::string node_name = "trajectory";
  void validate() const;  ///< throws ConfigError naming the field
};

/// The node. Construct, then spin_once() (tests) or run() (main).
class TrajectoryNode {
 public:
  /// `library` must outlive the node.
  TrajectoryNode(bus::Participant& p, const trajectory::GraspLibrary& library,
                 const trajectory::GeneratorConfig& generator,
                 std::vector<trajectory::ScriptEvent> script, TrajectoryNodeConfig config = {},
                 trajectory::SetpointProfile setpoints = {},
                 node::Dispatch dispatch = node::Dispatch::kThread);
  ~TrajectoryNode();
  TrajectoryNode(const TrajectoryNode&) = delete;
  TrajectoryNode& operator=(const TrajectoryNode&) = delete;

  /// Waits for a new SimClock tick (or `deadline`); publishes that tick's windows. Returns the
  /// number of windows published.
  int spin_once(bus::Trigger::Clock::time_point deadline);
  int run(const node::StopFlag& stop);
  void publish_status();
  [[nodiscard]] bus::NodeStatus make_status();

  [[nodiscard]] std::int64_t last_tick() const { return last_tick_; }
  [[nodiscard]] const trajectory::TrajectoryGenerator& generator() const { return *generator_; }
  /// Plant sessions seen after the first (each restarts the timeline from tick 0).
  [[nodiscard]] std::uint64_t epoch_changes() const { return epoch_changes_; }
  /// Status of the last tick (intent ignored, unknown grasp, ...).
  [[nodiscard]] trajectory::TickStatus last_status() const { return last_status_; }

 private:
  TrajectoryNodeConfig config_;
  /// The generator as built (script and set points from t = 0), and the running one: a new
  /// plant session (SimClock epoch) starts the running one again from the first.
  trajectory::TrajectoryGenerator initial_generator_;
  std::optional<trajectory::TrajectoryGenerator> generator_;
  std::uint32_t epoch_ = 0;
  bool have_epoch_ = false;
  std::uint64_t epoch_changes_ = 0;
  trajectory::TickOutput out_{};
  std::array<bus::LatestValue<bus::FingerState>, bus::kFingerCount> state_in_;
  bus::Writer<bus::TrajectoryWindow> window_writer_;
  std::unique_ptr<node::Executor> exec_;  // before the readers: the clock is its input
  std::unique_ptr<bus::Reader<bus::SimClock>> clock_reader_;
  std::unique_ptr<bus::Reader<bus::GraspIntent>> intent_reader_;
  std::unique_ptr<bus::Reader<bus::FingerState>> state_reader_;
  bool ready() noexcept;
  bool step() noexcept;
  void fill_status(bus::NodeStatus& st) noexcept;
  bus::SimClock clock_{};  // the tick to run (ready() took it)
  bool have_clock_ = false;
  int published_ = 0;
  std::int64_t last_tick_ = -1;
  trajectory::TickStatus last_status_ = trajectory::TickStatus::kOk;
  std::uint64_t seq_ = 0, status_seq_ = 0, write_errors_ = 0, skipped_ticks_ = 0, intents_ = 0,
                bad_intents_ = 0;
};

}  // namespace digitus::trajectory_node
