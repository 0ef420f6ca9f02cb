#pragma once
// The `digitus-finger` node's behaviour (docs/finger-node.md): one or several finger channels
// wired to the bus. Per finger it waits (Trigger, no polling) for FingerState{k} and a window,
// computes u(k) with the channel, publishes MotorCommand{tick k, seq}; it reports step-time
// statistics, deadline misses and the hold reasons in NodeStatus. Unit-tested over `fake`.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "digitus/bus/participant.hpp"
#include "digitus/controller/carima.hpp"
#include "digitus/controller/finger_controller.hpp"
#include "digitus/finger/finger_channel.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::finger {

/// Node settings: YAML keys of the same names (docs/finger-node.md); command-line flags
/// override fingers/controller/model.
struct FingerNodeConfig {
  std::vector<std::uint8_t> fingers;  ///< finger ids this node controls (>= 1, distinct)
  controller::ControllerKind kind = controller::ControllerKind::kGpcPreview;
  controller::ControllerConfig controller;
  ChannelConfig channel;
  /// Wall mode: wait at most this long after FingerState{k} for the window of tick k before
  /// aligning an older one (the trajectory's windows carry 3 ticks of slack, so an older
  /// window still holds the whole preview). < 0 (default): ts / 2. 0 takes the trajectory
  /// node off the state -> command path but acts on a new intent one tick later
  /// (docs/finger-node.md, measured).
  double window_wait_s = -1.0;
  /// Lockstep: the plant waits for us, so wait for the exact window of tick k (up to
  /// lockstep_wait_s); this is what makes a lockstep run equal to the offline simulation.
  bool lockstep = false;
  double lockstep_wait_s = 1.0;
  /// No FingerState for this long: hold (duty 0) and say so. < 0: 2 ts (the state deadline).
  double state_timeout_s = -1.0;
  double status_period_s = 0.5;  ///< NodeStatus rate
  std::uint32_t controller_id = 1;
  std::string node_name;  ///< NodeStatus key; "" = "finger_<names>"

  /// Throws ConfigError naming the field and its allowed range.
  void validate() const;
  [[nodiscard]] double effective_window_wait() const;
  [[nodiscard]] double effective_state_timeout() const;
};

/// "index" | "index,middle" | "all" -> ids; throws ConfigError listing the names.
std::vector<std::uint8_t> parse_fingers(const std::string& list);
/// Config from YAML text (keys as in FingerNodeConfig; `where` names the file in errors).
FingerNodeConfig finger_config_from_yaml(const std::string& path);
/// The effective config as YAML (for --print-config).
std::string to_yaml(const FingerNodeConfig& c);

/// The node. Construct, then spin_once() (tests) or run() (main).
class FingerNode {
 public:
  /// Designs one controller per finger on `model`; creates the readers and writers on `p`.
  /// `dispatch`: where the step runs (node::Executor).
  FingerNode(bus::Participant& p, const controller::CarimaModel& model, FingerNodeConfig config,
             node::Dispatch dispatch = node::Dispatch::kThread);
  ~FingerNode();
  FingerNode(const FingerNode&) = delete;
  FingerNode& operator=(const FingerNode&) = delete;

  /// Waits until some channel has a new state (and its window, or the window wait passed) or
  /// until `deadline`; handles every ready channel; returns the number of commands published.
  int spin_once(bus::Trigger::Clock::time_point deadline);
  /// Loops until stop; publishes NodeStatus every status_period_s. Returns the exit code.
  int run(const node::StopFlag& stop);
  /// Publishes NodeStatus now (also called by run()).
  void publish_status();
  /// The NodeStatus that publish_status() would send.
  [[nodiscard]] bus::NodeStatus make_status();

  [[nodiscard]] const FingerChannel& channel(std::size_t i) const { return *channels_[i].ch; }
  [[nodiscard]] std::size_t channel_count() const { return channels_.size(); }
  [[nodiscard]] std::uint64_t deadline_misses() const { return deadline_misses_; }
  [[nodiscard]] const FingerNodeConfig& config() const { return config_; }

 private:
  /// A FingerState and when the vendor's thread delivered it (the flight recorder's hop).
  struct RxState {
    bus::FingerState msg;
    std::uint64_t rx_ns = 0;
  };
  struct Slot {
    std::unique_ptr<FingerChannel> ch;
    bus::FingerState pending{};  // newest state not yet handled
    std::uint64_t pending_rx_ns = 0;
    bool have_pending = false;
    std::uint64_t pending_since_ns = 0;  // when we saw it
    bus::TrajectoryWindow window{};      // newest window
    bool have_window = false;
    std::uint64_t last_state_ns = 0;  // receipt time of the last handled state
    std::uint64_t seq = 0;
    std::uint32_t epoch = 0;  // the plant session of the states (FingerState::epoch)
    bool have_epoch = false;
    bool dt_reported = false;  // a window dt that is not ts was reported
  };
  void collect() noexcept;
  bool ready(const Slot& s, std::uint64_t now) const noexcept;
  bool any_ready() noexcept;
  bool step(const node::StepContext& ctx) noexcept;
  std::uint64_t next_wake() const noexcept;
  void fill_status(bus::NodeStatus& st);
  bool handle(Slot& s, std::uint64_t now) noexcept;
  void check_timeouts(std::uint64_t now) noexcept;

  FingerNodeConfig config_;
  std::array<int, bus::kFingerCount> slot_of_{};  // finger id -> slot index or -1
  std::vector<Slot> channels_;
  std::array<bus::LatestValue<RxState>, bus::kFingerCount> state_in_;
  std::array<bus::LatestValue<bus::TrajectoryWindow>, bus::kFingerCount> window_in_;
  bus::Writer<bus::MotorCommand> command_writer_;
  std::unique_ptr<node::Executor> exec_;  // before the readers: they are its inputs
  std::unique_ptr<bus::Reader<bus::FingerState>> state_reader_;
  std::unique_ptr<bus::Reader<bus::TrajectoryWindow>> window_reader_;
  std::uint64_t deadline_misses_ = 0;
  std::uint64_t write_errors_ = 0;
  int published_ = 0;  // commands of the last step
  std::int64_t last_tick_ = -1;  // newest tick commanded (the flight recorder's tick)
  std::string last_logged_;
};

}  // namespace digitus::finger
