#include "digitus/gateway/command_validator.hpp"

#include <cmath>

namespace digitus::gateway {

Verdict CommandValidator::check(const bus::MotorCommand& c, bool has_tick,
                                std::uint64_t tick) const noexcept {
  if (c.finger >= kFingers || !active_[c.finger]) return Verdict::kUnknownFinger;
  if (!has_tick) return Verdict::kNoState;
  if (!std::isfinite(c.duty_pct)) return Verdict::kNotFinite;
  if (std::fabs(c.duty_pct) > 100.0) return Verdict::kOutOfRange;
  if (c.tick > tick) return Verdict::kFuture;
  const std::uint64_t oldest = mode_ == ClockMode::kWall && tick > 0 ? tick - 1 : tick;
  if (c.tick < oldest) return Verdict::kStale;
  return Verdict::kAccepted;
}

}  // namespace digitus::gateway
