#pragma once
// Part 1 of 3 of the gateway: is this command, on its own, a valid duty for the plant's
// current tick? Pure: no state but the configuration, the caller passes the plant's tick.
#include <array>
#include <cstdint>

#include "digitus/gateway/safety_types.hpp"

namespace digitus::gateway {

class CommandValidator {
 public:
  CommandValidator(ClockMode mode, const std::array<bool, kFingers>& active)
      : mode_(mode), active_(active) {}

  /// kAccepted when c passes every content check against the plant's tick (has_tick:
  /// an encoder sample of the current session arrived; tick: its tick); otherwise the first
  /// failed check, in this order: kUnknownFinger, kNoState, kNotFinite, kOutOfRange, kFuture,
  /// kStale. Wall mode also takes k-1 (the plant still holds it over [k, k+1) when it
  /// arrives late); lockstep takes k only.
  [[nodiscard]] Verdict check(const bus::MotorCommand& c, bool has_tick,
                              std::uint64_t tick) const noexcept;

 private:
  ClockMode mode_;
  std::array<bool, kFingers> active_;
};

}  // namespace digitus::gateway
