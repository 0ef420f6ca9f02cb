#include "digitus/finger/finger_channel.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace digitus::finger {

std::string_view to_string(HoldReason r) noexcept {
  switch (r) {
    case HoldReason::kNone:
      return "running";
    case HoldReason::kNotStarted:
      return "not started";
    case HoldReason::kNoState:
      return "no fresh finger state";
    case HoldReason::kNoWindow:
      return "no trajectory window";
    case HoldReason::kStaleWindow:
      return "stale trajectory window";
    case HoldReason::kInvalidWindow:
      return "invalid trajectory window";
    case HoldReason::kInvalidState:
      return "invalid finger state";
    case HoldReason::kDiverged:
      return "law diverged (last output held, restarted)";
    case HoldReason::kStandingAside:
      return "standing aside (another command owner)";
  }
  return "?";
}

FingerChannel::FingerChannel(std::uint8_t finger, std::unique_ptr<controller::FingerController> ctl,
                             const ChannelConfig& config)
    : finger_(finger), ctl_(std::move(ctl)), config_(config) {}

ChannelStep FingerChannel::hold(HoldReason r) noexcept {
  ChannelStep s;
  s.hold = r;
  s.duty = 0.0;  // the safe state: the finger is a type-1 plant and holds at zero duty
  hold_ = r;
  running_ = false;
  ++counters_.holds;
  ++counters_.commands;
  return s;
}

void FingerChannel::on_state_timeout() noexcept {
  // Reported, not acted on: the law keeps its state, and the tick gap of the next state
  // decides whether it restarts (max_tick_gap). Late states are a machine stall or a skipped
  // plant tick far more often than a lost plant, and the gateway, which watches every
  // finger's deadline with its stall credit, is the one that takes a finger SAFE.
  hold_ = HoldReason::kNoState;
  ++counters_.state_timeouts;
}

void FingerChannel::swap_controller(std::unique_ptr<controller::FingerController>& ctl) noexcept {
  if (!ctl) return;
  std::swap(ctl_, ctl);
  swapped_ = true;
  ++counters_.swaps;
}

void FingerChannel::stand_aside(std::uint64_t tick) noexcept {
  last_tick_ = std::max(last_tick_, static_cast<std::int64_t>(tick));
  hold_ = HoldReason::kStandingAside;
  running_ = false;
  ++counters_.aside;
}

void FingerChannel::new_epoch() noexcept {
  last_tick_ = -1;
  running_ = false;
  hold_ = HoldReason::kNotStarted;
  ++counters_.epochs;
}

ChannelStep FingerChannel::on_state(const bus::FingerState& state,
                                    const bus::TrajectoryWindow* window) noexcept {
  const auto k = static_cast<std::int64_t>(state.tick);
  if (k <= last_tick_) {
    ++counters_.duplicates;
    ChannelStep s;
    s.skipped = true;
    s.hold = hold_;
    return s;
  }
  const std::int64_t gap = last_tick_ < 0 ? 0 : k - last_tick_ - 1;
  const std::int64_t previous_tick = last_tick_;
  last_tick_ = k;
  if (!std::isfinite(state.position_deg)) return hold(HoldReason::kInvalidState);
  if (window == nullptr) return hold(HoldReason::kNoWindow);
  const int wn = static_cast<int>(window->setpoints_deg.size);
  bool finite = wn >= 1 && wn <= static_cast<int>(bus::kMaxWindow);
  for (int i = 0; finite && i < wn; ++i) finite = std::isfinite(window->setpoints_deg[i]);
  if (!finite || std::fabs(window->dt - config_.ts) > 1e-9 * config_.ts)
    return hold(HoldReason::kInvalidWindow);

  // Align the window computed for tick k0 to our tick k (ARCHITECTURE.md section 3).
  const int n = config_.preview + 1;
  ChannelStep s;
  s.align = trajectory::align_window(window->setpoints_deg.data.data(), wn,
                                     static_cast<std::int64_t>(window->tick), k, aligned_.data(), n,
                                     config_.max_window_age);
  if (!s.align.ok()) {
    const ChannelStep h =
        hold(s.align.has(trajectory::AlignFlag::kStale) ? HoldReason::kStaleWindow
                                                        : HoldReason::kInvalidWindow);
    ChannelStep out = h;
    out.align = s.align;
    return out;
  }
  if (s.align.has(trajectory::AlignFlag::kHeldPastEnd)) ++counters_.held_past_end;

  // Bumpless (re)start: from rest at the measured position and the duty the plant holds (the
  // gateway's report: 0 before the first command, after a SAFE episode or an accepted hold;
  // the last duty after a gap the gateway rode through), 0 when the state does not say.
  if (!running_ || gap > config_.max_tick_gap) {
    ctl_->reset(state.position_deg,
                std::isfinite(state.applied_duty_pct) ? state.applied_duty_pct : 0.0);
    s.restarted = true;
    swapped_ = false;
    ++counters_.restarts;
  } else if (swapped_) {
    // A reloaded model takes over a running law: from the measured position and the duty the
    // plant holds (the gateway's report, else our last command), so u does not jump.
    ctl_->reset(state.position_deg, previous_tick == k - 1 && std::isfinite(state.applied_duty_pct)
                                        ? state.applied_duty_pct
                                        : last_duty_);
    swapped_ = false;
    s.restarted = true;
  } else if (previous_tick == k - 1 && std::isfinite(state.applied_duty_pct) &&
             state.applied_duty_pct != last_duty_) {
    // The gateway changed our last command (clamp, rate limit, joint guard, SAFE), or it came
    // too late for the plant: the law continues from what the plant really got. Equal duties
    // change nothing, bit for bit.
    ctl_->set_applied_input(state.applied_duty_pct);
    ++counters_.applied_corrections;
  }
  s.step = ctl_->step(state.position_deg, aligned_.data(), n, s.duty);
  if (s.step == controller::StepStatus::kInvalidInput) return hold(HoldReason::kInvalidState);
  if (s.step == controller::StepStatus::kDiverged) {
    // The law went non-finite: it held its last output and restarted itself at (y, u); the
    // command is that held value (finite by the controller's contract), reported.
    ++counters_.diverged;
    last_duty_ = s.duty;
    hold_ = HoldReason::kDiverged;
    s.hold = HoldReason::kDiverged;
    ++counters_.commands;
    return s;
  }
  if (s.step == controller::StepStatus::kSaturated ||
      s.step == controller::StepStatus::kConstrained)
    ++counters_.saturated;
  running_ = true;
  last_duty_ = s.duty;
  hold_ = HoldReason::kNone;
  ++counters_.commands;
  return s;
}

}  // namespace digitus::finger
