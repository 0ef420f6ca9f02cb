#pragma once
// Part 3 of 3 of the gateway: one finger's mode, OFF -> ACTIVE <-> SAFE, with the e-stop
// latch and recovery over consecutive fresh ticks. Pure: events in, mode out.
#include <cstdint>

#include "digitus/gateway/safety_types.hpp"

namespace digitus::gateway {

class FingerFsm {
 public:
  FingerFsm() = default;
  explicit FingerFsm(int recover_count) : recover_count_(recover_count) {}

  /// An admitted command for `tick` (validated, owned, new). OFF -> ACTIVE at once (SAFE if
  /// the e-stop is engaged); SAFE -> ACTIVE once `recover_count` admitted commands came for
  /// consecutive ticks t, t+1, ... with the e-stop released. Returns kAccepted when the
  /// finger is ACTIVE after it (its duty is forwarded), kAcceptedSafe otherwise.
  Verdict on_admitted(std::uint64_t tick) noexcept;
  /// A rejected command for this finger: recovery starts again.
  void on_rejected() noexcept { streak_ = 0; }
  /// Deadline or liveliness: ACTIVE -> SAFE (OFF -> SAFE too when `from_off`: a controller
  /// that never came within the start-up grace). Returns true on a transition.
  bool on_fault(SafeCause cause, bool from_off = false) noexcept;
  /// E-stop engaged: every commanded finger SAFE, latched; released: recovery counts only
  /// commands after the release.
  void on_estop(bool engaged) noexcept;
  /// A new plant session: a streak of the old ticks does not carry over.
  void new_epoch() noexcept { streak_ = 0; }

  [[nodiscard]] FingerMode mode() const { return mode_; }
  [[nodiscard]] SafeCause cause() const { return cause_; }
  [[nodiscard]] bool live() const { return mode_ == FingerMode::kActive; }
  [[nodiscard]] int streak() const { return streak_; }
  [[nodiscard]] bool estop() const { return estop_; }
  /// ACTIVE -> SAFE transitions (deadline, liveliness, e-stop), and OFF -> SAFE.
  [[nodiscard]] std::uint64_t safe_transitions() const { return safe_transitions_; }
  [[nodiscard]] std::uint64_t recoveries() const { return recoveries_; }

 private:
  void go_safe(SafeCause cause) noexcept;
  int recover_count_ = 5;
  FingerMode mode_ = FingerMode::kOff;
  SafeCause cause_ = SafeCause::kNone;
  bool estop_ = false;
  int streak_ = 0;
  std::uint64_t streak_tick_ = 0;
  std::uint64_t safe_transitions_ = 0;
  std::uint64_t recoveries_ = 0;
};

}  // namespace digitus::gateway
