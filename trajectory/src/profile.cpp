#include "digitus/trajectory/profile.hpp"

namespace digitus::trajectory {

std::string_view to_string(Profile p) noexcept {
  switch (p) {
    case Profile::kLinear:
      return "linear";
    case Profile::kMinimumJerk:
      return "minimum_jerk";
  }
  return "unknown";
}

std::optional<Profile> parse_profile(std::string_view name) noexcept {
  if (name == "linear") {
    return Profile::kLinear;
  }
  if (name == "minimum_jerk") {
    return Profile::kMinimumJerk;
  }
  return std::nullopt;
}

Segment Segment::hold(double x) noexcept {
  Segment s;
  s.x0_ = s.x1_ = x;
  s.c_[0] = x;
  return s;
}

Segment Segment::rest_to_rest(Profile profile, double x0, double x1, double t0,
                              double duration) noexcept {
  return from_state(profile, MotionState{x0, 0.0, 0.0}, x1, t0, duration);
}

Segment Segment::from_state(Profile profile, const MotionState& start, double x1, double t0,
                            double duration) noexcept {
  if (!(duration > 0.0)) {
    return hold(x1);
  }
  Segment s;
  s.t0_ = t0;
  s.duration_ = duration;
  s.x0_ = start.pos;
  s.x1_ = x1;
  s.c_[0] = start.pos;
  if (profile == Profile::kLinear) {
    // Linear ramp (the paper's seed ramp); matches position only.
    s.c_[1] = x1 - start.pos;
    return s;
  }
  // Minimum-jerk quintic in s = (t - t0)/T (Flash & Hogan 1985) with boundary conditions
  // x(0) = x0, x'(0) = v0 T, x''(0) = a0 T^2, x(1) = x1, x'(1) = x''(1) = 0. For v0 = a0 = 0
  // this is x0 + (x1 - x0)(10 s^3 - 15 s^4 + 6 s^5).
  const double c1 = start.vel * duration;
  const double c2 = 0.5 * start.acc * duration * duration;
  const double d = x1 - start.pos - c1 - c2;  // c3 + c4 + c5
  const double e = -c1 - 2.0 * c2;            // 3 c3 + 4 c4 + 5 c5
  const double f = -2.0 * c2;                 // 6 c3 + 12 c4 + 20 c5
  s.c_[1] = c1;
  s.c_[2] = c2;
  s.c_[3] = 10.0 * d - 4.0 * e + 0.5 * f;
  s.c_[4] = -15.0 * d + 7.0 * e - f;
  s.c_[5] = 6.0 * d - 3.0 * e + 0.5 * f;
  return s;
}

MotionState Segment::at(double t) const noexcept {
  if (duration_ <= 0.0 || t >= t0_ + duration_) {
    return MotionState{x1_, 0.0, 0.0};
  }
  if (t < t0_) {
    return MotionState{x0_, 0.0, 0.0};
  }
  const double s = (t - t0_) / duration_;
  // Horner for x(s), x'(s), x''(s); chain rule d/dt = (1/T) d/ds.
  double x = c_[5], dx = 5.0 * c_[5], ddx = 20.0 * c_[5];
  for (int i = 4; i >= 0; --i) {
    x = x * s + c_[static_cast<std::size_t>(i)];
  }
  for (int i = 4; i >= 1; --i) {
    dx = dx * s + static_cast<double>(i) * c_[static_cast<std::size_t>(i)];
  }
  for (int i = 4; i >= 2; --i) {
    ddx = ddx * s + static_cast<double>(i * (i - 1)) * c_[static_cast<std::size_t>(i)];
  }
  const double inv_t = 1.0 / duration_;
  return MotionState{x, dx * inv_t, ddx * inv_t * inv_t};
}

bool Segment::moving_at(double t) const noexcept {
  return duration_ > 0.0 && t >= t0_ && t < t0_ + duration_;
}

}  // namespace digitus::trajectory
