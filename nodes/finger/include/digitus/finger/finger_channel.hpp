#pragma once
// One finger's control channel of the `digitus-finger` node, as plain logic (no bus, no clock):
// a measured state for tick k and the newest trajectory window in, the duty u(k) out.
// ARCHITECTURE.md section 3: the window is aligned to the state's tick (shift by its age, hold
// the last value past its end); with no usable window or an invalid state the channel commands
// a safe hold (duty 0) and records why; a channel that was holding, or that skipped more than
// max_tick_gap ticks, restarts its controller bumplessly from the measured position and the
// duty the plant holds (FingerState.applied_duty_pct; 0, the gateway's SAFE duty, if unknown).
// A state that does not come in time (on_state_timeout) is reported, not commanded: no hold,
// no restart unless the next state's tick gap calls for one.
// The duty the gateway actually applied over the last tick (FingerState.applied_duty_pct: after
// its clamp, rate limit, joint guard or SAFE) is fed back into the controller before the next
// step, so that the law's past input is the plant's, not the command's (anti-windup).
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "digitus/bus/messages.hpp"
#include "digitus/controller/finger_controller.hpp"
#include "digitus/trajectory/window_align.hpp"

namespace digitus::finger {

/// Why a channel commands a safe hold instead of its control law.
enum class HoldReason : std::uint8_t {
  kNone = 0,       ///< the law is running
  kNotStarted,     ///< nothing received yet
  kNoState,        ///< no FingerState within the state timeout (reported; nothing commanded)
  kNoWindow,       ///< no TrajectoryWindow received yet for this finger
  kStaleWindow,    ///< the newest window is older than max_window_age ticks
  kInvalidWindow,  ///< empty window, wrong dt, or set points not finite
  kInvalidState,   ///< position not finite
  kDiverged,       ///< the law went non-finite: its last output is held, the law restarted
  kStandingAside,  ///< another command owner (digitus-commission) drives the finger
};
std::string_view to_string(HoldReason r) noexcept;

/// Settings of a channel (part of the node's YAML config).
struct ChannelConfig {
  double ts = 0.01;        ///< sample time, s; a window's dt must match it (1e-9 rel.)
  int preview = 20;        ///< future set points after w(k) handed to the controller
  int max_window_age = 5;  ///< a window older than this many ticks is stale: hold
  int max_tick_gap = 2;    ///< more ticks skipped than this: bumpless restart
};

/// Outcome of one tick of a channel. Never thrown: this is the per-cycle path.
struct [[nodiscard]] ChannelStep {
  double duty = 0.0;                    ///< the command to publish, %
  HoldReason hold = HoldReason::kNone;  ///< != kNone: duty is the safe hold 0 (kDiverged: the
                                        ///< law's last finite output, held)
  trajectory::AlignStatus align{};      ///< how the window was aligned (when one was used)
  controller::StepStatus step = controller::StepStatus::kOk;
  bool restarted = false;  ///< the controller was reset(y, applied duty) before this step
  bool skipped = false;    ///< duplicate or old tick: nothing to publish
};

/// Counters of a channel since construction.
struct ChannelCounters {
  std::uint64_t commands = 0, holds = 0, restarts = 0, held_past_end = 0, saturated = 0,
                duplicates = 0, state_timeouts = 0;
  std::uint64_t applied_corrections = 0;  ///< steps whose past input the gateway had changed
  std::uint64_t epochs = 0;    ///< plant restarts followed (new_epoch)
  std::uint64_t diverged = 0;  ///< steps whose law went non-finite (held, restarted)
  std::uint64_t swaps = 0;     ///< controllers replaced (a reloaded model)
  std::uint64_t aside = 0;     ///< ticks left to another command owner
};

/// The control channel of one finger. on_state() never throws nor allocates.
class FingerChannel {
 public:
  /// `ctl` is the finger's controller (design time); config is validated by the node.
  FingerChannel(std::uint8_t finger, std::unique_ptr<controller::FingerController> ctl,
                const ChannelConfig& config);

  /// Tick k = state.tick: aligns `window` (nullptr when none) to k, runs the law, or holds.
  ChannelStep on_state(const bus::FingerState& state, const bus::TrajectoryWindow* window) noexcept;
  /// No state arrived in time: reported (hold_reason kNoState, counted) until the next state.
  /// Nothing is commanded and the law is not stopped: the next state's tick gap decides a
  /// restart (more than max_tick_gap ticks skipped), as for any gap.
  void on_state_timeout() noexcept;
  /// The plant restarted (a new FingerState epoch): its ticks count from 0 again; the law
  /// restarts bumplessly on the next state.
  void new_epoch() noexcept;
  /// Replaces the controller at this step boundary (a reloaded model; designed off the
  /// control thread). The new law takes over bumplessly at the next state: reset from that
  /// state's position and the duty last commanded (a running law), so the command continues
  /// from the old one instead of jumping to 0. `ctl` receives the old controller, to be freed
  /// off the control thread. No allocation.
  void swap_controller(std::unique_ptr<controller::FingerController>& ctl) noexcept;
  /// Tick k is left to another command owner: nothing is commanded, the law restarts
  /// bumplessly (from the duty the plant then holds) when the channel resumes.
  void stand_aside(std::uint64_t tick) noexcept;

  [[nodiscard]] std::uint8_t finger() const noexcept { return finger_; }
  [[nodiscard]] HoldReason hold_reason() const noexcept { return hold_; }
  /// Last tick handled (-1 before the first).
  [[nodiscard]] std::int64_t last_tick() const noexcept { return last_tick_; }
  [[nodiscard]] const ChannelCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const controller::FingerController& controller() const noexcept { return *ctl_; }

 private:
  ChannelStep hold(HoldReason r) noexcept;

  std::uint8_t finger_;
  std::unique_ptr<controller::FingerController> ctl_;
  ChannelConfig config_;
  std::array<double, bus::kMaxWindow> aligned_{};
  std::int64_t last_tick_ = -1;
  bool running_ = false;  // the law ran at last_tick_
  double last_duty_ = 0.0;  // the law's command at last_tick_
  HoldReason hold_ = HoldReason::kNotStarted;
  bool swapped_ = false;  // a new controller waits for its bumpless start
  ChannelCounters counters_;
};

}  // namespace digitus::finger
