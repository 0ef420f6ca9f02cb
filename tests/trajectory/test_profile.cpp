// Transition profiles against their closed forms (Flash & Hogan 1985; the paper's linear ramp).
#include <catch2/catch.hpp>

#include <cmath>

#include "digitus/trajectory/profile.hpp"

using namespace digitus::trajectory;

namespace {
// Independent closed forms, written out here rather than taken from the library.
double min_jerk_closed(double x0, double x1, double s) {
  return x0 + (x1 - x0) * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
}
double pos(const Segment& seg, double t) { return seg.at(t).pos; }
// Central finite differences of the position only (independent of at().vel / at().acc).
double fd_vel(const Segment& seg, double t, double h) {
  return (pos(seg, t + h) - pos(seg, t - h)) / (2 * h);
}
double fd_acc(const Segment& seg, double t, double h) {
  return (pos(seg, t + h) - 2 * pos(seg, t) + pos(seg, t - h)) / (h * h);
}
}  // namespace

TEST_CASE("minimum-jerk rest-to-rest matches Flash-Hogan closed form", "[profile]") {
  const double x0 = 10, x1 = 90, t0 = 2.0, T = 0.8;
  const Segment seg = Segment::rest_to_rest(Profile::kMinimumJerk, x0, x1, t0, T);
  for (int i = 0; i <= 100; ++i) {
    const double s = i / 100.0;
    CHECK(pos(seg, t0 + s * T) == Approx(min_jerk_closed(x0, x1, s)).margin(1e-9));
  }
  // Midpoint: 10/8 - 15/16 + 6/32 = 1/2.
  CHECK(pos(seg, t0 + T / 2) == Approx(50.0).margin(1e-12));
  // Peak velocity at the midpoint: 30/16 (x1 - x0)/T = 1.875 * 80 / 0.8.
  CHECK(seg.at(t0 + T / 2).vel == Approx(1.875 * 80 / 0.8).epsilon(1e-12));
  // Held outside the transition.
  CHECK(pos(seg, t0 - 1.0) == x0);
  CHECK(pos(seg, t0 + T + 1.0) == x1);
}

TEST_CASE("minimum-jerk velocity and acceleration vanish at both ends", "[profile]") {
  const Segment seg = Segment::rest_to_rest(Profile::kMinimumJerk, 0, 100, 1.0, 1.0);
  for (double t : {1.0, 2.0}) {
    const MotionState st = seg.at(t);
    CHECK(st.vel == Approx(0.0).margin(1e-9));
    CHECK(st.acc == Approx(0.0).margin(1e-9));
  }
  // Finite differences just inside the ends: v ~ 30 D s^2/T, a ~ 60 D s/T^2, both -> 0.
  // At a distance d inside an end |a| ~ 60 D d / T^3 (to first order); |v| ~ 30 D d^2 / T^3.
  const double h = 1e-5, d = 2 * h, D = 100.0;
  CHECK(std::fabs(fd_vel(seg, 1.0 + d, h)) < 1.1 * 30 * D * 9 * h * h + 1e-6);
  CHECK(std::fabs(fd_vel(seg, 2.0 - d, h)) < 1.1 * 30 * D * 9 * h * h + 1e-6);
  CHECK(std::fabs(fd_acc(seg, 1.0 + d, h)) < 1.1 * 60 * D * d + 0.05);
  CHECK(std::fabs(fd_acc(seg, 2.0 - d, h)) < 1.1 * 60 * D * d + 0.05);
  // The reported derivatives agree with finite differences of the position mid-motion.
  for (double t : {1.2, 1.5, 1.77}) {
    CHECK(seg.at(t).vel == Approx(fd_vel(seg, t, 1e-5)).epsilon(1e-6));
    CHECK(seg.at(t).acc == Approx(fd_acc(seg, t, 1e-4)).epsilon(1e-4).margin(1e-3));
  }
}

TEST_CASE("linear profile equals the ramp x0 + (x1 - x0)(t - t0)/T", "[profile]") {
  // The paper's seed ramp: 0 -> 100 deg over 1 s from t = 2.5 s.
  const Segment seg = Segment::rest_to_rest(Profile::kLinear, 0, 100, 2.5, 1.0);
  for (int k = 200; k <= 400; ++k) {
    const double t = k * 0.01;
    const double expect = t <= 2.5 ? 0.0 : (t >= 3.5 ? 100.0 : 100.0 * (t - 2.5) / 1.0);
    CHECK(pos(seg, t) == Approx(expect).margin(1e-9));
  }
  CHECK(seg.at(3.0).vel == Approx(100.0));
}

TEST_CASE("minimum-jerk from a moving state matches position, velocity, acceleration",
          "[profile]") {
  const MotionState start{40.0, 120.0, -300.0};
  const double t0 = 0.5, T = 0.7, x1 = 5.0;
  const Segment seg = Segment::from_state(Profile::kMinimumJerk, start, x1, t0, T);
  const double h = 1e-5;
  // One-sided differences from t0 (the segment is only defined from t0 on).
  const double p0 = pos(seg, t0), p1 = pos(seg, t0 + h), p2 = pos(seg, t0 + 2 * h);
  CHECK(p0 == Approx(40.0).margin(1e-12));
  CHECK((p1 - p0) / h == Approx(120.0).epsilon(1e-3));
  CHECK((p2 - 2 * p1 + p0) / (h * h) == Approx(-300.0).epsilon(2e-2));
  // Rest at the target at t0 + T.
  CHECK(pos(seg, t0 + T) == Approx(x1).margin(1e-9));
  CHECK(std::fabs(fd_vel(seg, t0 + T - 1e-4, 1e-4)) < 1e-2);
  CHECK(seg.at(t0 + T - 1e-9).acc == Approx(0.0).margin(1e-3));
}

TEST_CASE("profile names round-trip - unknown names are rejected", "[profile]") {
  CHECK(parse_profile("linear") == Profile::kLinear);
  CHECK(parse_profile("minimum_jerk") == Profile::kMinimumJerk);
  CHECK_FALSE(parse_profile("cubic").has_value());
  CHECK(to_string(Profile::kMinimumJerk) == "minimum_jerk");
}
