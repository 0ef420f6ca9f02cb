#pragma once
// The gateway process's behaviour over the bus: a plant backend (simulated hand over
// plant/encoder + plant/actuation now, a hardware driver later), the command, e-stop and
// liveliness inputs, FingerState / Actuation / GatewayStatus / NodeStatus outputs (and
// SimClock, the Actuation mirror and HandTouch for a hardware plant).
// docs/gateway.md.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "digitus/bus/participant.hpp"
#include "digitus/gateway/gateway_core.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"
#include "digitus/node/stall_watch.hpp"

namespace digitus::gateway {

/// The gateway's plant side (ros2_control's hardware interface idea): the simulated hand and
/// a motor driver implement the same two calls.
class PlantBackend {
 public:
  virtual ~PlantBackend() = default;
  /// Newest encoder sample since the last call; false when none.
  [[nodiscard]] virtual bool take_encoder(bus::EncoderSample& out) noexcept = 0;
  /// Applies validated duties. Never throws.
  [[nodiscard]] virtual bus::WriteStatus send(const bus::Actuation& a) noexcept = 0;
  /// Samples received so far (wakes the gateway loop).
  [[nodiscard]] virtual std::uint64_t received() const noexcept = 0;
  /// When the newest sample arrived (now_ns clock; 0 = unknown), for the flight recorder.
  [[nodiscard]] virtual std::uint64_t last_receive_ns() const noexcept { return 0; }
  /// False while the link to a hardware plant is lost (no valid reply within its timeout, a
  /// hang-up): the gateway puts every ACTIVE finger SAFE (SafeCause::kPlantLost).
  [[nodiscard]] virtual bool link_ok(std::uint64_t now_ns) const noexcept {
    (void)now_ns;
    return true;
  }
  /// Refines the FingerStates the core built from the sample take_encoder() returned last
  /// (a hand that measures velocity itself, or reports a finger over a limit: over_limit,
  /// counted per finger in GatewayStatus). Never allocates.
  virtual void refine_states(std::array<bus::FingerState, kFingers>& states) const noexcept {
    (void)states;
  }
  /// True when the plant has touch sensors: the gateway then publishes hand/touch.
  [[nodiscard]] virtual bool provides_touch() const noexcept { return false; }
  /// The touch sensors of the sample take_encoder() returned last (raw and force_n; the
  /// gateway stamps it); false when that reply carried none. Never allocates.
  [[nodiscard]] virtual bool touch(bus::HandTouch& out) const noexcept {
    (void)out;
    return false;
  }
  /// True for a hardware plant: its ticks are the stack's clock. The gateway then publishes
  /// SimClock{k} for every new sample (the trajectory node's clock) and mirrors every
  /// Actuation on plant/actuation (monitors and recorders; there is no digitus-plant).
  [[nodiscard]] virtual bool owns_clock() const noexcept { return false; }
  /// A short text for NodeStatus (link health); empty by default.
  virtual void describe(char* text, std::size_t n) const noexcept {
    if (n > 0) text[0] = '\0';
  }
};

/// Backend for the simulated hand (digitus-plant) over plant/encoder and plant/actuation; the
/// encoder reader is an input of `exec` (it wakes or steps the gateway).
std::unique_ptr<PlantBackend> make_sim_backend(bus::Participant& p, node::Executor& exec);

/// Which plant the gateway drives: "sim" (digitus-plant over the bus) or "ability-hand".
enum class BackendKind : std::uint8_t { kSim, kAbilityHand };
/// "sim" | "ability-hand"; ConfigError listing both.
BackendKind parse_backend(const std::string& s);
const char* to_string(BackendKind k);

/// The Ability Hand's link settings (ability_hand_backend.hpp validates them).
struct HandLinkOptions {
  std::string device;
  int baud = 460800;
  int address = 0x50;
  int reply_variant = 2;
  bool stuffing = true;
  /// Missing replies in a row that lose the link (AbilityHandOptions::link_timeout_ts);
  /// 0: the gateway's deadline_ts. The host's serial path must fit in it (docs/hardware.md
  /// "Link budget").
  double link_timeout_ts = 0;
};

/// Node options besides the core's config.
struct GatewayNodeOptions {
  std::string name = "gateway";
  double status_period_s = 0.1;
  bool verbose = true;  ///< log SAFE transitions and the first rejections to stderr
  BackendKind backend = BackendKind::kSim;
  HandLinkOptions hand;
};

/// The calibration a backend's counts need (deg_per_count, limits) for the fingers the
/// config file does not calibrate itself: the Ability Hand's position unit is 150/32767 deg.
void apply_backend_calibration(BackendKind k, GatewayConfig& c,
                               const std::array<bool, kFingers>& calibrated_in_file);
/// Checks the node options (backend, hand link) and their fit with the core config (the
/// Ability Hand needs wall mode: a hand does not wait). ConfigError naming the field.
void validate_node_options(const GatewayConfig& c, const GatewayNodeOptions& o);
/// The backend of `o` (nullptr for sim: GatewayNode makes the bus backend itself).
std::unique_ptr<PlantBackend> make_backend(const GatewayConfig& c, const GatewayNodeOptions& o,
                                           node::Executor& exec);

/// Config file (YAML) -> core config + node options. Unknown keys and bad values throw
/// ConfigError naming file, line and key. Empty path: the embedded defaults. `backend`
/// (a --backend flag) overrides the file's before the backend's calibration defaults apply;
/// `calibrated` (optional) tells which fingers the file calibrates. The fields of
/// `ability_hand` are validated as read; validate_node_options (after the flags) checks that
/// they fit together (a device given, wall mode).
void load_gateway_config(const std::string& path, GatewayConfig& core, GatewayNodeOptions& node,
                         const std::string& backend = "",
                         std::array<bool, kFingers>* calibrated = nullptr);
/// The effective configuration as YAML (--print-config).
std::string to_yaml(const GatewayConfig& core, const GatewayNodeOptions& node);

/// Wires a GatewayCore to the bus through a node::Executor: it steps on every input (encoder
/// sample, command, e-stop) and at least every Ts/4 (deadline checks).
class GatewayNode {
 public:
  /// backend = nullptr: the backend options.backend names (the simulated hand on p, or the
  /// Ability Hand on options.hand.device, started at once).
  GatewayNode(bus::Participant& p, const GatewayConfig& config, GatewayNodeOptions options,
              std::unique_ptr<PlantBackend> backend = nullptr,
              node::Dispatch dispatch = node::Dispatch::kThread);
  ~GatewayNode();
  GatewayNode(const GatewayNode&) = delete;
  GatewayNode& operator=(const GatewayNode&) = delete;

  /// Runs until stop is set; returns 0.
  int run(const node::StopFlag& stop);
  /// One pass of the loop at now_ns (tests call it directly after writing samples over fake).
  void spin_once(std::uint64_t now_ns) noexcept;

  const GatewayCore& core() const { return core_; }
  const PlantBackend& backend() const { return *backend_; }
  /// The node's flight recorder (tests: what incidents it armed).
  node::FlightRecorder& recorder() { return exec_.recorder(); }
  /// State-to-actuation latency summary (us) so far.
  node::StepStats::Summary latency() { return latency_.summary(); }
  std::uint64_t actuations_sent() const { return actuations_sent_; }

 private:
  void publish_gateway_status(std::uint64_t now_ns) noexcept;
  void fill_status(bus::NodeStatus& n) noexcept;
  void send_actuation(std::uint64_t now_ns) noexcept;
  /// A deadline miss as the gateway sees it (late command, uncommanded ticks): an incident
  /// for the flight recorder. `prev_tick` is the owner's last admitted tick (if had_tick).
  void note_miss(const bus::MotorCommand& c, Verdict v, bool had_tick, std::uint64_t prev_tick,
                 std::uint64_t now_ns) noexcept;
  std::uint64_t inputs_received() const noexcept;

  GatewayCore core_;
  GatewayNodeOptions options_;
  node::Executor exec_;  // before the inputs
  std::unique_ptr<PlantBackend> backend_;
  /// A command, when the vendor's thread delivered it (the flight recorder's hop) and from
  /// which writer (ownership, liveliness).
  struct RxCommand {
    bus::MotorCommand msg;
    std::uint64_t rx_ns = 0;
    std::uint64_t writer = 0;
  };
  bus::SampleQueue<RxCommand> command_queue_{256};  // every command validated and counted
  bus::Reader<bus::MotorCommand> commands_;
  bus::Reader<bus::EmergencyStop> estop_;
  bus::Writer<bus::FingerState> states_;
  bus::Writer<bus::GatewayStatus> gw_status_;
  std::uint64_t seen_inputs_ = 0;
  /// Command writers that lost liveliness (DDS thread -> loop); a full queue is counted.
  bus::SampleQueue<std::uint64_t> liveliness_lost_{64};
  std::atomic<std::uint64_t> liveliness_overflow_{0};
  std::uint64_t liveliness_unowned_ = 0;  ///< lost writers that owned no finger
  std::array<bus::FingerState, kFingers> state_buf_{};
  std::array<FingerMode, kFingers> last_mode_{};
  /// FingerState{k} published -> Actuation{k} sent (the first one per tick that carries a
  /// command for k), in us: the gateway's view of state-to-actuation latency.
  node::StepStats latency_{65536};
  std::uint64_t state_sent_ns_ = 0;
  bool latency_taken_ = true;
  bool sent_for_tick_ = false;
  std::uint64_t actuation_seq_ = 0;
  std::uint64_t actuations_sent_ = 0;
  std::uint64_t status_seq_ = 0;
  std::uint64_t next_status_ns_ = 0;
  std::uint64_t rejections_logged_ = 0;
  /// Hardware backends (owns_clock): the stack's clock and the actuation record on the bus.
  std::unique_ptr<bus::Writer<bus::SimClock>> clock_;
  std::unique_ptr<bus::Writer<bus::Actuation>> actuation_mirror_;
  std::unique_ptr<bus::Writer<bus::HandTouch>> touch_;  ///< a plant with touch sensors
  std::uint64_t touch_seq_ = 0;
  std::uint64_t clock_seq_ = 0;
  bool link_ok_ = true;  ///< the backend's link, as last seen
  std::uint64_t plant_losses_ = 0;
  /// Per finger: ticks whose FingerState the backend marked over_limit (GatewayStatus).
  std::array<std::uint64_t, kFingers> over_limit_ticks_{};
  /// Wall mode with cpu_stall_credit_s > 0, where SCHED_FIFO 99 is permitted: time a CPU
  /// did not run is credited to the deadlines (GatewayCore::credit_stall).
  std::unique_ptr<node::StallWatch> cpu_watch_;
};

}  // namespace digitus::gateway
