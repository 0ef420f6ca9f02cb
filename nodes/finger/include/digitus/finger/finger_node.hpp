#pragma once
// The `digitus-finger` node's behaviour (docs/finger-node.md): one or several finger channels
// wired to the bus. Per finger it waits (Trigger, no polling) for FingerState{k} and a window,
// computes u(k) with the channel, publishes MotorCommand{tick k, seq}; it reports step-time
// statistics, deadline misses and the hold reasons in NodeStatus. Unit-tested over `fake`.
#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "digitus/bus/participant.hpp"
#include "digitus/controller/carima.hpp"
#include "digitus/controller/finger_controller.hpp"
#include "digitus/finger/finger_channel.hpp"
#include "digitus/finger/model_reload.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::finger {

/// Below this sample time the default window wait is 0: one tick of intent latency is then
/// under 5 ms, while a wait of ts/2 leaves the step too little of the period for this
/// machine's wake-up tails (docs/finger-node.md, measured at 1 kHz).
inline constexpr double kWindowWaitMinTs = 0.005;

/// Node settings: YAML keys of the same names (docs/finger-node.md); command-line flags
/// override fingers/controller/model.
struct FingerNodeConfig {
  std::vector<std::uint8_t> fingers;  ///< finger ids this node controls (>= 1, distinct)
  controller::ControllerKind kind = controller::ControllerKind::kGpcPreview;
  controller::ControllerConfig controller;
  ChannelConfig channel;
  /// Wall mode: wait at most this long after FingerState{k} for the window of tick k before
  /// aligning an older one (the trajectory's windows carry 3 ticks of slack, so an older
  /// window still holds the whole preview). 0 takes the trajectory node off the state ->
  /// command path but acts on a new intent one tick later. < 0 (default): ts / 2 when ts is
  /// at least kWindowWaitMinTs, else 0 (docs/finger-node.md, measured).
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
  /// The model file is checked this often for a change (mtime, size, then its hash) by a
  /// thread of its own; 0: never (docs/finger-node.md "Model reload").
  double model_poll_s = 1.0;
  /// A MotorCommand for one of our fingers from another controller_id (digitus-commission)
  /// makes the channel stand aside (no commands) until this long after the last one; 0: never.
  double stand_aside_s = 0.5;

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
  /// `model_path`: the file `model` came from; when given, the node reloads it when it
  /// changes (poll_model(), and run()'s model thread).
  FingerNode(bus::Participant& p, const controller::CarimaModel& model, FingerNodeConfig config,
             node::Dispatch dispatch = node::Dispatch::kThread, std::string model_path = "");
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
  /// Commands sent again for a repeated state of the tick last commanded (collect()).
  [[nodiscard]] std::uint64_t resent_commands() const { return resent_; }
  [[nodiscard]] const FingerNodeConfig& config() const { return config_; }

  /// Non-real-time part of the model reload: when the model file changed (or `force`), reads
  /// and checks it, designs the new controllers and stages them; the control loop swaps them
  /// in at its next step boundary (bumpless, FingerChannel::swap_controller). A file that
  /// fails validation, is unstable beyond the integrator or whose design fails is refused:
  /// the old controllers keep running, the refusal is counted, logged and in NodeStatus.
  /// Returns true when a new model was staged. Called by run()'s model thread; tests call it.
  bool poll_model(bool force = false);
  /// The model running now (after the last swap).
  [[nodiscard]] ModelInfo running_model() const;
  [[nodiscard]] std::uint32_t model_reloads() const { return reloads_.load(); }

  /// What handle_model_request did with a system/model request.
  enum class RequestOutcome : std::uint8_t {
    kIgnored,   ///< addressed to another node
    kAccepted,  ///< validated and staged; its file is the node's model file from now on
    kRefused,   ///< the old model keeps running; the reason is in NodeStatus.command_reason
    kBusy       ///< the previous staged model is not swapped in yet: try again
  };
  /// Non-real-time: a system/model request (docs/finger-node.md "Reload on a bus command").
  /// Checks it is ours (addressed_to, model_request_refusal), then reads, checks and designs
  /// the file exactly as poll_model does for a changed file (a request reloads even an
  /// unchanged file: it was asked for); the answer goes to NodeStatus (command_request_id,
  /// command_result, command_reason). Called by run()'s model thread; tests call it.
  RequestOutcome handle_model_request(const bus::ModelCommand& c);
  /// Handles the requests the bus delivered (queued by the reader's callback); returns how
  /// many were answered. Called by run()'s model thread; tests call it.
  int poll_model_requests();
  [[nodiscard]] std::uint32_t model_refusals() const { return refusals_.load(); }

 private:
  /// A sample and when the vendor's thread delivered it (the flight recorder's hop).
  template <class T>
  struct Received {
    T msg;
    std::uint64_t rx_ns = 0;
  };
  using RxState = Received<bus::FingerState>;
  using RxWindow = Received<bus::TrajectoryWindow>;
  struct Slot {
    std::unique_ptr<FingerChannel> ch;
    bus::FingerState pending{};  // the oldest state not yet handled (it may wait for its window)
    std::uint64_t pending_rx_ns = 0;
    bool have_pending = false;
    std::uint64_t pending_since_ns = 0;  // when we saw it
    bus::FingerState next{};  // a later state that came while `pending` waited: it ends the wait
    std::uint64_t next_rx_ns = 0;
    std::uint64_t next_since_ns = 0;
    bool have_next = false;
    std::uint64_t cmd_rx_ns = 0;  // receipt time of the state of last_cmd (the miss measure)
    bus::TrajectoryWindow window{};      // newest window
    bool have_window = false;
    std::uint64_t last_state_ns = 0;  // receipt time of the last handled state
    std::uint64_t seq = 0;
    std::uint32_t epoch = 0;  // the plant session of the states (FingerState::epoch)
    bool have_epoch = false;
    bool dt_reported = false;  // a window dt that is not ts was reported
    bool unsent = false;       // last_cmd written in this step, not flushed yet
    bus::MotorCommand last_cmd{};  // the last command a step wrote (its tick: the sent tick)
    bool have_last_cmd = false;
    bool resend = false;  // its state came again: send last_cmd again (no second step)
  };
  void collect() noexcept;
  bool ready(const Slot& s, std::uint64_t now) const noexcept;
  bool any_ready() noexcept;
  bool step(const node::StepContext& ctx) noexcept;
  std::uint64_t next_wake() const noexcept;
  void fill_status(bus::NodeStatus& st);
  bool handle(Slot& s, std::uint64_t now) noexcept;
  static void promote_next(Slot& s) noexcept;  // next -> pending
  void sent() noexcept;  // flushes the step's commands, marks them written, counts misses
  void check_timeouts(std::uint64_t now) noexcept;
  void swap_staged() noexcept;
  /// Frees the controllers a swap handed back; false while the staged ones are not taken.
  bool take_back_staged();
  enum class Staging : std::uint8_t { kStaged, kUnchanged, kRefused };
  /// Reads, checks, designs and stages the model file at `path` (why: the refusal).
  Staging stage_model(const std::string& path, bool skip_unchanged, std::string& why);
  void stamp_file(const std::string& path);
  void set_note(const std::string& note);

  FingerNodeConfig config_;
  std::array<int, bus::kFingerCount> slot_of_{};  // finger id -> slot index or -1
  std::vector<Slot> channels_;
  std::array<bus::LatestValue<RxState>, bus::kFingerCount> state_in_;
  std::array<bus::LatestValue<RxWindow>, bus::kFingerCount> window_in_;
  bus::Writer<bus::MotorCommand> command_writer_;
  std::unique_ptr<node::Executor> exec_;  // before the readers: they are its inputs
  std::unique_ptr<bus::Reader<bus::FingerState>> state_reader_;
  std::unique_ptr<bus::Reader<bus::TrajectoryWindow>> window_reader_;
  std::uint64_t deadline_misses_ = 0;
  std::uint64_t write_errors_ = 0;
  std::uint64_t resent_ = 0;
  int published_ = 0;  // commands of the last step
  std::int64_t last_tick_ = -1;  // newest tick commanded (the flight recorder's tick)
  std::string last_logged_;

  // Model reload: the staged controllers (one per channel) cross from the model thread to the
  // control thread under model_mutex_ (try_lock on the control side: it never waits); the old
  // ones come back the same way and are freed on the model thread.
  controller::CarimaModel model_;  // the running design's model (kind, config in config_)
  std::string model_path_;
  std::int64_t file_mtime_ns_ = 0;
  std::int64_t file_size_ = -1;
  mutable std::mutex model_mutex_;
  std::vector<std::unique_ptr<controller::FingerController>> staged_;
  std::atomic<bool> staged_ready_{false};
  ModelInfo running_info_, staged_info_;
  std::atomic<std::uint32_t> reloads_{0}, refusals_{0};
  std::array<char, 96> note_{};
  // Standing aside: when another owner's command for finger f was last seen (now_ns).
  std::array<std::atomic<std::uint64_t>, bus::kFingerCount> foreign_ns_{};
  std::unique_ptr<bus::Reader<bus::MotorCommand>> command_reader_;
  // system/model requests: queued by the reader's callback (a DDS thread), answered by the
  // model thread; the answer is reported in NodeStatus (under model_mutex_).
  std::mutex request_mutex_;
  std::deque<bus::ModelCommand> requests_;
  std::uint64_t answered_request_ = 0;
  std::uint8_t answer_result_ = bus::NodeStatus::kCommandNone;
  std::array<char, 128> answer_reason_{};
  std::unique_ptr<bus::Reader<bus::ModelCommand>> model_command_reader_;
};

}  // namespace digitus::finger
