#pragma once
// The motor gateway's validation and safety logic as a plain class (no bus, no clock, no
// threads): the node feeds it encoder samples, commands, liveliness and e-stop events with a
// time stamp, and publishes what it returns. ARCHITECTURE.md sections 2-3, docs/gateway.md.
#include <array>
#include <cstdint>
#include <string>

#include "digitus/bus/messages.hpp"

namespace digitus::gateway {

inline constexpr std::size_t kFingers = bus::kFingerCount;

enum class ClockMode : std::uint8_t { kWall, kLockstep };
/// "wall" | "lockstep"; throws ConfigError listing both.
ClockMode parse_clock_mode(const std::string& s);
const char* to_string(ClockMode m);

/// Per-finger mode, as published in GatewayStatus::mode.
enum class FingerMode : std::uint8_t {
  kOff = 0,     ///< not active, or no command yet (duty 0)
  kActive = 1,  ///< validated commands are forwarded
  kSafe = 2     ///< duty 0 until `recover_count` consecutive valid commands
};

/// Why a finger went SAFE (last cause), for logs and status text.
enum class SafeCause : std::uint8_t { kNone, kDeadline, kLiveliness, kEmergencyStop };
const char* to_string(SafeCause c);

/// Verdict on one MotorCommand. Everything but kAccepted* is a rejection: counted, never
/// forwarded.
enum class [[nodiscard]] Verdict : std::uint8_t {
  kAccepted,        ///< forwarded (possibly clamped / rate-limited / joint-guarded)
  kAcceptedSafe,    ///< valid, counts towards recovery, but the finger stays SAFE (duty 0)
  kUnknownFinger,   ///< finger id >= 6 or finger not active in this gateway
  kNotFinite,       ///< NaN or infinite duty
  kOutOfRange,      ///< |duty| > 100
  kStale,           ///< tick older than allowed (k, or k-1 in wall mode), or not newer than
                    ///< the last accepted tick
  kFuture,          ///< tick ahead of the plant's tick
  kOutOfSequence,   ///< seq not strictly increasing for this finger and owner
  kWrongOwner,      ///< controller_id differs from the live owner of the finger
  kNoState          ///< no encoder sample yet: nothing to validate the tick against
};
const char* to_string(Verdict v);
inline bool accepted(Verdict v) { return v == Verdict::kAccepted || v == Verdict::kAcceptedSafe; }

/// Gateway settings; in-class defaults are the embedded defaults (docs/gateway.md).
struct GatewayConfig {
  ClockMode mode = ClockMode::kWall;
  double ts_s = 0.01;                         ///< sample time Ts
  std::array<bool, kFingers> active{true, true, true, true, true, true};
  std::array<double, kFingers> deg_per_count{};  ///< calibration; default 360/250 each
  double duty_limit_pct = 100.0;              ///< clamp (<= 100)
  double rate_limit_pct_per_tick = 100.0;     ///< max |duty(k) - duty(k-1)|
  bool joint_guard = true;                    ///< zero duty pushing past a joint limit
  std::array<double, kFingers> min_deg{};     ///< joint limits; default 0
  std::array<double, kFingers> max_deg{};     ///< default: the simulated hand's end stops
  double deadline_ts = 2.0;                   ///< command deadline in sample periods
  double startup_grace_s = 10.0;              ///< deadline before a finger's first command
  int recover_count = 5;                      ///< consecutive valid commands to leave SAFE

  GatewayConfig();
  /// Throws ConfigError naming the field and the allowed range.
  void validate() const;
};

/// Per-finger rejection and event counters (also summed into GatewayStatus).
struct FingerCounters {
  std::uint64_t accepted = 0;
  std::uint64_t invalid = 0;  ///< not finite, out of range, unknown, future, sequence, owner
  std::uint64_t stale = 0;
  std::uint64_t out_of_sequence = 0;
  std::uint64_t wrong_owner = 0;
  std::uint64_t clamped = 0;
  std::uint64_t rate_limited = 0;
  std::uint64_t joint_guarded = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t liveliness_losses = 0;
  std::uint64_t safe_transitions = 0;
};

/// The gateway's state machine. Never throws and never allocates after construction; every
/// method is called from one thread.
class GatewayCore {
 public:
  /// Validates config (ConfigError).
  explicit GatewayCore(const GatewayConfig& config);

  /// Plant tick k: converts counts to FingerState per finger (out[i], for active fingers),
  /// makes k the current tick. Returns false for an out-of-order sample (tick < current): ignored.
  [[nodiscard]] bool on_encoder(const bus::EncoderSample& s, std::uint64_t now_ns,
                                std::array<bus::FingerState, kFingers>& out) noexcept;
  /// Validates one command received at now_ns.
  Verdict on_command(const bus::MotorCommand& c, std::uint64_t now_ns) noexcept;
  /// A controller lost liveliness: its finger goes SAFE at once.
  void on_liveliness_lost(std::size_t finger) noexcept;
  /// Emergency stop engaged: every finger SAFE and held there until it is released.
  void on_estop(bool engaged) noexcept;
  /// Deadline supervision: an ACTIVE finger that has not answered a plant tick within
  /// deadline_ts * Ts of that tick's encoder sample goes SAFE (a finger that never sent a
  /// command: after startup_grace_s). Returns how many fingers
  /// went SAFE now. Call on every encoder sample and on a timer of at most Ts / 2.
  int check_deadlines(std::uint64_t now_ns) noexcept;
  /// Lockstep: true when every active finger has its command for the current tick, or is
  /// SAFE and was waited for one deadline since the tick's encoder sample. An ACTIVE finger
  /// blocks until its command or its deadline (check_deadlines); a finger that never sent a
  /// command blocks for the start-up grace.
  [[nodiscard]] bool ready(std::uint64_t now_ns) const noexcept;
  /// The Actuation for the current tick with the validated duties (0 for SAFE/OFF fingers).
  void actuation(bus::Actuation& out) const noexcept;
  /// Finger f's duty in that Actuation (FingerState.applied_duty_pct of the next tick).
  [[nodiscard]] double applied_duty(std::size_t f) const noexcept;
  /// Fills mode and counters.
  void status(bus::GatewayStatus& out) const noexcept;

  [[nodiscard]] FingerMode mode(std::size_t f) const { return fingers_.at(f).mode; }
  [[nodiscard]] SafeCause safe_cause(std::size_t f) const { return fingers_.at(f).cause; }
  [[nodiscard]] double duty(std::size_t f) const { return fingers_.at(f).duty; }
  [[nodiscard]] const FingerCounters& counters(std::size_t f) const { return fingers_.at(f).n; }
  [[nodiscard]] std::uint64_t last_valid_ns(std::size_t f) const { return fingers_.at(f).last_valid_ns; }
  /// True when a plant tick has waited at least for_ns for finger f's command (f owes one).
  [[nodiscard]] bool awaiting_command(std::size_t f, std::uint64_t now_ns,
                                      std::uint64_t for_ns) const {
    const auto& s = fingers_.at(f);
    return s.pending && now_ns >= s.pending_since_ns + for_ns;
  }
  [[nodiscard]] bool has_tick() const { return has_tick_; }
  [[nodiscard]] std::uint64_t tick() const { return tick_; }
  [[nodiscard]] bool estop() const { return estop_; }
  const GatewayConfig& config() const { return config_; }

 private:
  struct FingerSlot {
    FingerMode mode = FingerMode::kOff;
    SafeCause cause = SafeCause::kNone;
    bool ever_commanded = false;
    bool has_owner = false;
    std::uint32_t owner = 0;
    bool has_seq = false;
    std::uint64_t last_seq = 0;
    bool has_tick = false;
    std::uint64_t last_tick = 0;   ///< tick of the last accepted command
    std::uint64_t last_valid_ns = 0;
    bool pending = false;              ///< a plant tick is waiting for this finger's command
    std::uint64_t pending_since_ns = 0;  ///< when the oldest unanswered tick arrived
    int valid_streak = 0;          ///< consecutive valid commands while SAFE
    double duty = 0.0;             ///< validated duty being applied
    double position_deg = 0.0;     ///< last measured position (joint guard)
    FingerCounters n;
  };
  void go_safe(FingerSlot& s, SafeCause cause) noexcept;
  Verdict reject(FingerSlot& s, Verdict v) noexcept;
  double shape_duty(std::size_t f, double duty) noexcept;

  GatewayConfig config_;
  std::array<FingerSlot, kFingers> fingers_{};
  std::uint64_t start_ns_ = 0;
  bool started_ = false;
  bool has_tick_ = false;
  std::uint64_t tick_ = 0;
  std::uint64_t tick_start_ns_ = 0;
  bool estop_ = false;
  std::uint64_t invalid_unknown_finger_ = 0;
};

}  // namespace digitus::gateway
