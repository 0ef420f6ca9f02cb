#pragma once
// The motor gateway's validation and safety logic as a plain class (no bus, no clock, no
// threads): the node feeds it encoder samples, commands, liveliness and e-stop events with a
// time stamp, and publishes what it returns. It composes three pure parts per finger:
// CommandValidator (content), OwnershipTracker (who and which tick), FingerFsm (mode), and
// adds what needs the clock: calibration, deadlines, duty shaping. ARCHITECTURE.md sections
// 2-3, docs/gateway.md.
#include <array>
#include <cstdint>
#include <string>

#include "digitus/bus/messages.hpp"
#include "digitus/gateway/command_validator.hpp"
#include "digitus/gateway/finger_fsm.hpp"
#include "digitus/gateway/ownership_tracker.hpp"
#include "digitus/gateway/safety_types.hpp"

namespace digitus::gateway {

/// Gateway settings; in-class defaults are the embedded defaults (docs/gateway.md).
struct GatewayConfig {
  ClockMode mode = ClockMode::kWall;
  double ts_s = 0.01;                         ///< sample time Ts
  std::array<bool, kFingers> active{true, true, true, true, true, true};
  /// Calibration, > 0 (positive duty raises the angle: the joint guard relies on it; a
  /// reversed encoder is the hand backend's to correct); default 360/250 each.
  std::array<double, kFingers> deg_per_count{};
  double duty_limit_pct = 100.0;              ///< clamp (<= 100)
  double rate_limit_pct_per_tick = 100.0;     ///< max |duty(k) - duty(k-1)|
  bool joint_guard = true;                    ///< zero duty pushing past a joint limit
  std::array<double, kFingers> min_deg{};     ///< joint limits; default 0
  std::array<double, kFingers> max_deg{};     ///< default: the simulated hand's end stops
  double deadline_ts = 2.0;                   ///< command deadline in sample periods (wall)
  /// Lockstep: the wall time an ACTIVE finger's controller may take to answer a tick before
  /// it is taken as dead (SAFE). Simulated time waits for it, so this only detects a dead or
  /// hung controller; 2 Ts of wall time would make a lockstep run depend on the machine's load.
  double lockstep_deadline_s = 2.0;
  double startup_grace_s = 10.0;              ///< deadline before a finger's first command
  int recover_count = 5;  ///< valid commands for consecutive ticks to leave SAFE
  /// Wall mode: the most time a CPU did not run (a stopped vCPU, seen by a SCHED_FIFO 99
  /// watch thread per CPU: node::StallWatch) may extend one tick's command deadline
  /// (credit_stall); 0 (default): no watch, no credit. It bounds what the credit can cost: a
  /// controller that stops answering goes SAFE at most this much later.
  double cpu_stall_credit_s = 0.0;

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
  std::uint64_t recoveries = 0;   ///< SAFE -> ACTIVE
  std::uint64_t takeovers = 0;    ///< a new or restarted controller took the finger over
  /// Every verdict on this finger's commands, indexed by Verdict (kUnknownFinger: none).
  std::array<std::uint64_t, kVerdictCount> verdicts{};
};

/// The gateway's state machine. Never throws and never allocates after construction; every
/// method is called from one thread.
class GatewayCore {
 public:
  /// Validates config (ConfigError).
  explicit GatewayCore(const GatewayConfig& config);

  /// Plant tick k: converts counts to FingerState per finger (out[i], for active fingers),
  /// makes k the current tick. A sample of another epoch (a restarted plant) starts a new
  /// session: tick bookkeeping reset, modes kept. Returns false for an out-of-order sample
  /// (tick < current in the same epoch): ignored.
  [[nodiscard]] bool on_encoder(const bus::EncoderSample& s, std::uint64_t now_ns,
                                std::array<bus::FingerState, kFingers>& out) noexcept;
  /// Validates one command received at now_ns from DDS writer `writer` (SampleInfo::writer).
  Verdict on_command(const bus::MotorCommand& c, std::uint64_t now_ns,
                     std::uint64_t writer = 0) noexcept;
  /// DDS writer `writer` lost liveliness: in wall mode every ACTIVE finger it owns goes SAFE
  /// at once; in lockstep the loss is counted and the lockstep deadline decides (a lease is
  /// wall time, which lockstep does not keep). Returns how many fingers it owned (0: not an
  /// owner's writer, or writer 0 = unknown).
  int on_liveliness_lost(std::uint64_t writer) noexcept;
  /// The plant link is lost (a hardware backend saw no valid reply within its timeout, or a
  /// hang-up): every ACTIVE finger SAFE at once. It recovers like any SAFE finger, over
  /// `recover_count` commands for consecutive fresh ticks once samples flow again. Returns how
  /// many fingers went SAFE.
  int on_plant_lost() noexcept;
  /// Emergency stop engaged: every finger SAFE and held there until it is released.
  void on_estop(bool engaged) noexcept;
  /// Deadline supervision: an ACTIVE finger that has not answered a plant tick within
  /// deadline_ts * Ts of that tick's encoder sample goes SAFE (a finger that never sent a
  /// command: after startup_grace_s). A command of the finger's owner for tick k answers k
  /// and every earlier tick, even when it comes too late to be applied (stale): the deadline
  /// then runs from the sample of the first tick after k. Returns how many fingers
  /// went SAFE now. Call on every encoder sample and on a timer of at most Ts / 2.
  int check_deadlines(std::uint64_t now_ns) noexcept;
  /// The caller (the gateway's loop) runs at now_ns, at least every Ts / 2 by the contract
  /// of check_deadlines. A longer gap since the last call is time the gateway was not
  /// running (off the CPU, or the whole machine stopped: a hypervisor, an SMI): no deadline
  /// counts that blind time beyond Ts / 2, since the supervisor could neither see nor act
  /// and, in a machine stall, the controllers it watches were stopped with it. A controller
  /// that died then goes SAFE deadline_ts * Ts after the gateway runs again, at most. Call
  /// first thing on every wake-up, before the samples and commands it brings. Returns the
  /// gap since the last call when it was longer than Ts / 2 (0: none).
  std::uint64_t watching(std::uint64_t now_ns) noexcept;
  /// A CPU did not run during [from_ns, to_ns] (node::StallWatch::not_running): the
  /// controller waited for may have been on it, stopped with it. Every pending deadline that
  /// began before to_ns moves later by the part of the interval after its start that no
  /// earlier call (nor watching()) credited, each tick's deadline by at most
  /// cpu_stall_credit_s in all; the deadlines of later ticks' samples move too. A controller
  /// hung in user space leaves its CPU's watch thread running (it preempts any user-space
  /// work), so it gets no credit. Call before check_deadlines. Returns the time newly credited.
  std::uint64_t credit_stall(std::uint64_t from_ns, std::uint64_t to_ns) noexcept;
  /// CPU stall time credit_stall counted (each instant once) and the calls that counted some.
  [[nodiscard]] std::uint64_t cpu_stall_ns() const { return cpu_stall_ns_; }
  [[nodiscard]] std::uint64_t cpu_stalls() const { return cpu_stalls_; }
  /// Gaps longer than Ts / 2 watching() saw, the time it credited for them in all (each gap
  /// less Ts / 2), and the longest gap.
  [[nodiscard]] std::uint64_t blind_gaps() const { return blind_gaps_; }
  [[nodiscard]] std::uint64_t blind_ns() const { return blind_ns_; }
  [[nodiscard]] std::uint64_t longest_gap_ns() const { return longest_gap_ns_; }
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

  [[nodiscard]] FingerMode mode(std::size_t f) const { return fingers_.at(f).fsm.mode(); }
  [[nodiscard]] SafeCause safe_cause(std::size_t f) const { return fingers_.at(f).fsm.cause(); }
  [[nodiscard]] const OwnershipTracker& ownership(std::size_t f) const { return fingers_.at(f).own; }
  [[nodiscard]] double duty(std::size_t f) const { return fingers_.at(f).duty; }
  [[nodiscard]] const FingerCounters& counters(std::size_t f) const { return fingers_.at(f).n; }
  [[nodiscard]] std::uint64_t last_valid_ns(std::size_t f) const { return fingers_.at(f).last_valid_ns; }
  [[nodiscard]] bool has_tick() const { return has_tick_; }
  [[nodiscard]] std::uint64_t tick() const { return tick_; }
  [[nodiscard]] std::uint32_t epoch() const { return epoch_; }
  /// Plant sessions seen after the first (restarts).
  [[nodiscard]] std::uint64_t epoch_changes() const { return epoch_changes_; }
  /// Commands for a finger id >= 6 or an inactive finger.
  [[nodiscard]] std::uint64_t unknown_finger_commands() const { return invalid_unknown_finger_; }
  [[nodiscard]] bool estop() const { return estop_; }
  const GatewayConfig& config() const { return config_; }

 private:
  struct FingerSlot {
    OwnershipTracker own;
    FingerFsm fsm;
    bool ever_commanded = false;
    std::uint64_t last_valid_ns = 0;
    bool pending = false;              ///< a plant tick is waiting for this finger's command
    std::uint64_t pending_tick = 0;    ///< the oldest unanswered tick
    std::uint64_t pending_since_ns = 0;  ///< when its encoder sample arrived
    std::uint64_t stall_credit_ns = 0;   ///< credit_stall's share of the pending deadline
    double duty = 0.0;             ///< validated duty being applied
    double position_deg = 0.0;     ///< last measured position (joint guard, velocity)
    double velocity_deg_s = 0.0;   ///< last velocity (a repeated tick repeats it)
    bool has_position = false;     ///< position_deg is of this session, at tick position_tick
    std::uint64_t position_tick = 0;
    FingerCounters n;
  };
  Verdict reject(FingerSlot& s, Verdict v) noexcept;
  double shape_duty(std::size_t f, double duty) noexcept;
  void new_epoch(std::uint32_t epoch) noexcept;
  void go_safe(FingerSlot& s, SafeCause cause, bool from_off = false) noexcept;
  /// The owner's command for `tick` came: every tick up to it is answered.
  void answered(FingerSlot& s, std::uint64_t tick) noexcept;

  GatewayConfig config_;
  CommandValidator validator_;
  std::array<FingerSlot, kFingers> fingers_{};
  std::uint64_t start_ns_ = 0;
  bool started_ = false;
  bool has_tick_ = false;
  std::uint64_t tick_ = 0;
  std::uint64_t tick_start_ns_ = 0;
  /// The arrival times of the last encoder samples of this session, by tick % size (the
  /// deadline of a tick after a late-answered one runs from its own sample).
  struct Sample {
    std::uint64_t tick = 0, ns = 0;
    std::uint64_t stall_credit_ns = 0;  ///< credit_stall's share of ns
    bool set = false;
  };
  std::array<Sample, 16> samples_{};
  bool estop_ = false;
  std::uint32_t epoch_ = 0;
  std::uint64_t epoch_changes_ = 0;
  std::uint64_t invalid_unknown_finger_ = 0;
  std::uint64_t watched_ns_ = 0;  ///< the last watching() call (0: none yet)
  std::uint64_t blind_gaps_ = 0, blind_ns_ = 0, longest_gap_ns_ = 0;
  std::uint64_t credited_until_ns_ = 0;  ///< no instant before it is credited twice
  std::uint64_t cpu_stall_ns_ = 0, cpu_stalls_ = 0;
};

}  // namespace digitus::gateway
