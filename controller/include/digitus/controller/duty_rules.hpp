#pragma once
// The motor path's duty rules: clamp, rate limit, joint guard. The gateway (nodes/gateway, the
// only writer of actuation) applies them to every accepted command; the offline closed loop
// (sim/) applies the very same function when asked to (`digitus-sim --gateway-limits`), so an
// offline run and a distributed one see the same duties (docs/architecture.md, "Control
// timing"; the lockstep-equivalence test).

namespace digitus::controller {

/// Limits of one finger's motor path.
struct DutyLimits {
  double duty_limit_pct = 100.0;           ///< |duty| <= this
  double rate_limit_pct_per_tick = 100.0;  ///< |duty(k) - duty(k-1)| <= this
  bool joint_guard = true;                 ///< no duty that drives further into a joint limit
  double min_deg = 0.0, max_deg = 110.0;   ///< the joint's range
};

/// What the rules did to one duty.
struct DutyShaped {
  double duty = 0.0;
  bool clamped = false, rate_limited = false, joint_guarded = false;
};

/// The duty to apply for `duty` (finite, checked by the caller), given the duty applied over
/// the previous tick and the measured position. In this order: clamp to +-duty_limit, limit
/// the change, then zero a duty that pushes past min_deg/max_deg when the joint is there.
[[nodiscard]] constexpr DutyShaped shape_duty(const DutyLimits& l, double duty,
                                              double previous_duty, double position_deg) noexcept {
  DutyShaped s;
  if (duty > l.duty_limit_pct || duty < -l.duty_limit_pct) {
    duty = duty > l.duty_limit_pct ? l.duty_limit_pct : -l.duty_limit_pct;
    s.clamped = true;
  }
  const double r = l.rate_limit_pct_per_tick;
  if (duty > previous_duty + r || duty < previous_duty - r) {
    duty = duty > previous_duty + r ? previous_duty + r : previous_duty - r;
    s.rate_limited = true;
  }
  if (l.joint_guard &&
      ((position_deg >= l.max_deg && duty > 0.0) || (position_deg <= l.min_deg && duty < 0.0))) {
    duty = 0.0;
    s.joint_guarded = true;
  }
  s.duty = duty;
  return s;
}

}  // namespace digitus::controller
