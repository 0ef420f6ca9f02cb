#include "digitus/gateway/finger_fsm.hpp"

namespace digitus::gateway {

Verdict FingerFsm::on_admitted(std::uint64_t tick) noexcept {
  if (mode_ == FingerMode::kOff) {
    if (estop_) {
      go_safe(SafeCause::kEmergencyStop);
      return Verdict::kAcceptedSafe;
    }
    mode_ = FingerMode::kActive;
    return Verdict::kAccepted;
  }
  if (mode_ == FingerMode::kActive) return Verdict::kAccepted;
  if (estop_) return Verdict::kAcceptedSafe;  // latched: nothing counts while engaged
  // Consecutive fresh ticks: t, t+1, ...; a gap starts the count again.
  streak_ = streak_ > 0 && tick == streak_tick_ + 1 ? streak_ + 1 : 1;
  streak_tick_ = tick;
  if (streak_ < recover_count_) return Verdict::kAcceptedSafe;
  mode_ = FingerMode::kActive;  // hysteresis passed: resume from duty 0, rate-limited
  cause_ = SafeCause::kNone;
  streak_ = 0;
  ++recoveries_;
  return Verdict::kAccepted;
}

void FingerFsm::go_safe(SafeCause cause) noexcept {
  if (mode_ != FingerMode::kSafe) ++safe_transitions_;
  mode_ = FingerMode::kSafe;
  cause_ = cause;
  streak_ = 0;
}

bool FingerFsm::on_fault(SafeCause cause, bool from_off) noexcept {
  if (mode_ == FingerMode::kActive || (from_off && mode_ == FingerMode::kOff)) {
    go_safe(cause);
    return true;
  }
  return false;
}

void FingerFsm::on_estop(bool engaged) noexcept {
  estop_ = engaged;
  if (engaged && mode_ != FingerMode::kOff) go_safe(SafeCause::kEmergencyStop);
  streak_ = 0;  // recovery counts only commands after the release
}

}  // namespace digitus::gateway
