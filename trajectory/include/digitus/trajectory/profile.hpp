#pragma once
// Transition profiles between two set points and the one-DoF motion segment built from them.
//   linear:       the paper's seed ramp (section 4.2: 0 -> 100 deg in 1 s), x(s) = x0 + (x1-x0) s
//   minimum_jerk: Flash & Hogan 1985, x(s) = x0 + (x1-x0)(10 s^3 - 15 s^4 + 6 s^5), s = t/T;
//                 with a non-zero initial velocity/acceleration (a replan mid-motion) the
//                 quintic that minimises jerk under those boundary conditions.
#include <array>
#include <optional>
#include <string_view>

namespace digitus::trajectory {

/// Shape of a transition (YAML: linear | minimum_jerk).
enum class Profile { kLinear, kMinimumJerk };

/// "linear" | "minimum_jerk".
std::string_view to_string(Profile p) noexcept;
/// The profile of a name, or nullopt.
std::optional<Profile> parse_profile(std::string_view name) noexcept;

/// Position, velocity and acceleration of a set point (deg, deg/s, deg/s^2).
struct MotionState {
  double pos = 0.0;
  double vel = 0.0;
  double acc = 0.0;
};

/// One DoF's motion: hold `x0` before `t0`, follow a polynomial of s = (t - t0)/T over
/// [t0, t0 + T], hold `x1` after. Evaluation is closed-form, noexcept, allocation-free.
class Segment {
 public:
  /// A hold at x from the beginning of time.
  static Segment hold(double x) noexcept;
  /// Rest-to-rest transition x0 -> x1 over [t0, t0 + duration] (duration > 0).
  static Segment rest_to_rest(Profile profile, double x0, double x1, double t0,
                              double duration) noexcept;
  /// Transition from `start` (at t0) to rest at x1 at t0 + duration. For minimum_jerk the
  /// quintic matches position, velocity and acceleration at t0 (so a replan is C2); for
  /// linear only the position (a linear ramp has a velocity step at each end by definition).
  static Segment from_state(Profile profile, const MotionState& start, double x1, double t0,
                            double duration) noexcept;

  [[nodiscard]] MotionState at(double t) const noexcept;
  [[nodiscard]] double start_time() const noexcept { return t0_; }
  [[nodiscard]] double end_time() const noexcept { return t0_ + duration_; }
  [[nodiscard]] double target() const noexcept { return x1_; }
  /// True while t is inside the transition (t0 <= t < t0 + T) of a non-trivial motion.
  [[nodiscard]] bool moving_at(double t) const noexcept;

 private:
  double t0_ = 0.0;
  double duration_ = 0.0;  ///< 0 for a hold
  double x0_ = 0.0, x1_ = 0.0;
  std::array<double, 6> c_{};  ///< x(s) = sum c_i s^i on [0, 1]
};

}  // namespace digitus::trajectory
