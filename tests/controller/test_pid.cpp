#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/controller/carima.hpp"
#include "digitus/controller/pid.hpp"
#include "test_support.hpp"

using namespace digitus::controller;
using digitus::testing::PositionSim;

TEST_CASE("Ziegler-Nichols ultimate point of a delayed integrator matches the analytic one",
          "[pid][tuning]") {
  // G(z) = b z^-2 / (1 - z^-1): phase -3w/2 - pi/2 = -pi at w = pi/3, |G| = b / (2 sin(pi/6))
  // = b, so Ku = 1 / b and Tu = 2 pi Ts / (pi / 3) = 6 Ts.
  CarimaModel m;
  m.integrating = true;
  m.a = Poly::Ones(1);
  const double b = 0.37, ts = 0.02;
  m.b = (Poly(1) << b).finished();
  m.nk = 2;
  m.ts = ts;
  const UltimatePoint up = ultimate_point(m);
  CHECK(up.w180 == Approx(M_PI / 3).epsilon(1e-9));
  CHECK(up.ku == Approx(1 / b).epsilon(1e-9));
  CHECK(up.tu == Approx(6 * ts).epsilon(1e-9));
}

TEST_CASE("a P loop at the ultimate gain oscillates with the ultimate period", "[pid][tuning]") {
  // Independent check by simulation on a finger-like model (integrator + lag, ZOH).
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  const UltimatePoint up = ultimate_point(m);
  PositionSim plant(m);
  std::vector<double> y;
  for (int t = 0; t < 3000; ++t) {
    const double yt = plant.output_now();
    y.push_back(yt);
    plant.u.push_back(up.ku * (1.0 - yt));  // unit set point
  }
  // Late peaks neither grow nor decay, and are Tu apart.
  std::vector<int> peaks;
  for (int t = 2000; t < 2999; ++t) {
    if (y[t] > y[t - 1] && y[t] >= y[t + 1]) peaks.push_back(t);
  }
  REQUIRE(peaks.size() >= 3);
  const double period = (peaks.back() - peaks.front()) * m.ts / (peaks.size() - 1);
  CHECK(period == Approx(up.tu).epsilon(0.05));
  const double e_first = std::abs(y[peaks.front()] - 1.0), e_last = std::abs(y[peaks.back()] - 1.0);
  CHECK(e_last == Approx(e_first).epsilon(0.02));
}

TEST_CASE("ZN table", "[pid][tuning]") {
  UltimatePoint up;
  up.ku = 2.0;
  up.tu = 0.6;
  const PidParams pid = ziegler_nichols(up, ZnRule::kPID, 0.01);
  CHECK(pid.kp == Approx(1.2));
  CHECK(pid.ti == Approx(0.3));
  CHECK(pid.td == Approx(0.075));
  const PidParams pi = ziegler_nichols(up, ZnRule::kPI, 0.01);
  CHECK(pi.kp == Approx(0.9));
  CHECK(pi.ti == Approx(0.5));
  CHECK(pi.td == 0.0);
}

TEST_CASE("PID output equals the textbook recursion written out", "[pid]") {
  PidParams p;
  p.kp = 2.0;
  p.ti = 0.5;
  p.td = 0.1;
  p.n = 8;
  p.ts = 0.01;
  p.u_min = -1e9;
  p.u_max = 1e9;
  Pid pid(p);
  pid.reset(0, 0, 0);
  double i = 0, d = 0, yold = 0;
  const double ad = p.td / (p.td + p.n * p.ts), bd = p.kp * p.td * p.n / (p.td + p.n * p.ts);
  for (int k = 0; k < 50; ++k) {
    const double w = 1.0, y = 0.02 * k * k / 50.0;
    double u = 0;
    (void)pid.step(w, y, u);
    d = ad * d - bd * (y - yold);
    const double expect = p.kp * (w - y) + i + d;
    i += p.kp * p.ts / p.ti * (w - y);
    yold = y;
    CHECK(u == Approx(expect).margin(1e-12));
  }
}

TEST_CASE("PI with anti-windup recovers from saturation sooner than without", "[pid]") {
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  auto overshoot = [&](double tt) {
    PidParams p = ziegler_nichols(ultimate_point(m), ZnRule::kPI, 0.01);
    p.u_min = -10;
    p.u_max = 10;
    p.tt = tt;
    Pid pi(p);
    pi.reset(0, 0, 0);
    PositionSim plant(m);
    double ymax = 0;
    for (int t = 0; t < 3000; ++t) {
      const double y = plant.output_now();
      ymax = std::max(ymax, y);
      double u = 0;
      (void)pi.step(100.0, y, u);
      plant.u.push_back(u);
    }
    return ymax - 100.0;
  };
  const double with_aw = overshoot(0.0);    // default tracking time
  const double without = overshoot(1e12);  // tracking effectively off
  CHECK(with_aw < 0.5 * without);
}

TEST_CASE("manual to automatic transfer is bumpless", "[pid]") {
  PidParams p;
  p.kp = 3;
  p.ti = 0.2;
  p.td = 0.05;
  Pid pid(p);
  for (int k = 0; k < 20; ++k) pid.track(10.0, 4.0, 37.5);
  double u = 0;
  (void)pid.step(10.0, 4.0, u);
  CHECK(u == Approx(37.5).margin(1e-9));
  // A parameter change does not bump the output either: with constant signals the next output
  // differs only by the integral of the error over one sample (with the old gain).
  PidParams q = p;
  q.kp = 6;
  pid.set_params(q, 10.0, 4.0);
  double u2 = 0;
  (void)pid.step(10.0, 4.0, u2);
  CHECK(u2 == Approx(u + p.kp * p.ts / p.ti * (10.0 - 4.0)).margin(1e-9));
}

TEST_CASE("PID configuration errors name the field", "[pid]") {
  PidParams p;
  p.ti = 0;
  CHECK_THROWS_WITH(Pid(p), Catch::Matchers::Contains("ti"));
  p = PidParams{};
  p.ts = -1;
  CHECK_THROWS_AS(Pid(p), digitus::ConfigError);
}

TEST_CASE("PID contains a non-finite step - last output held, bumpless restart", "[pid]") {
  PidParams p;
  p.kp = 2.0;
  p.ti = 0.5;
  p.td = 0.1;
  p.n = 8;
  p.ts = 0.01;
  Pid pid(p);
  pid.reset(5.0, 4.0, 0.0);
  double u = 0;
  for (int k = 0; k < 10; ++k) REQUIRE(pid.step(5.0, 4.0, u) != StepStatus::kDiverged);
  const double last = u;
  // Finite inputs whose difference overflows: w - y = +inf. std::clamp would pass a NaN
  // (and an inf would saturate silently while the integral became inf for good).
  CHECK(pid.step(1.7e308, -1.7e308, u) == StepStatus::kDiverged);
  CHECK(u == last);
  // The restart is bumpless at (w, y, u): the next step from the same signals is the one of
  // a PID reset there by hand.
  Pid by_hand(p);
  by_hand.reset(5.0, 4.0, last);
  double u_ref = 0, u_next = 0;
  (void)by_hand.step(5.0, 4.0, u_ref);
  pid.reset(5.0, 4.0, last);
  (void)pid.step(5.0, 4.0, u_next);
  CHECK(std::isfinite(u_next));
  CHECK(u_next == Approx(u_ref).margin(1e-12));
}

namespace {
// A PI with round numbers for hand computation: kp = 2, Ti = 0.5 s, h = 0.01 s, so the
// integral gain per sample is bi = kp h / Ti = 0.04; Tt = 0.1 s, so ar = h / Tt = 0.1.
PidParams hand_pi() {
  PidParams p;
  p.kp = 2.0;
  p.ti = 0.5;
  p.td = 0.0;
  p.tt = 0.1;
  p.ts = 0.01;
  p.u_min = -100.0;
  p.u_max = 100.0;
  return p;
}
}  // namespace

TEST_CASE("anti-windup: at saturation the integrator stops at the back-calculation fixed point",
          "[pid][antiwindup]") {
  // e = 100 held, u_max = 10: I(k+1) = I(k) + bi e + ar (u_max - P - I(k)) has the fixed point
  // I* = u_max - P + bi e / ar = 10 - 200 + 0.04 * 100 / 0.1 = -150, reached geometrically
  // with ratio 1 - ar = 0.9, from I(0) = 0: I(k) = -150 (1 - 0.9^k).
  PidParams p = hand_pi();
  p.u_max = 10.0;
  Pid pid(p);
  pid.reset(0.0, 0.0, 0.0);  // I = 0
  for (int k = 1; k <= 300; ++k) {
    double u = 0;
    const StepStatus s = pid.step(100.0, 0.0, u);
    CHECK(u == 10.0);
    CHECK(s == StepStatus::kSaturated);
    REQUIRE(pid.integral() == Approx(-150.0 * (1.0 - std::pow(0.9, k))).margin(1e-9));
  }
}

TEST_CASE("anti-windup: a finger held at an end stop unwinds the integrator to zero duty",
          "[pid][antiwindup]") {
  // The seed ramp's end: set point 0 at the open stop (0 deg), error exactly 0, integrator at
  // -100 (wound up on the ramp down). Without a stop the output stays -100 for ever: a stalled
  // motor at full duty. With the stop known, the output acting is 0, so back-calculation gives
  // I(k) = -100 (1 - ar)^k = -100 * 0.9^k, and u(k) = I(k-1) (P = D = 0).
  for (const bool stop_known : {false, true}) {
    INFO("stop known " << stop_known);
    PidParams p = hand_pi();
    if (stop_known) p.stop_min = 0.0;
    Pid pid(p);
    pid.reset(0.0, 0.0, -100.0);  // I = -100 - P = -100
    for (int k = 0; k < 50; ++k) {
      double u = 0;
      (void)pid.step(0.0, 0.0, u);
      const double expect = stop_known ? -100.0 * std::pow(0.9, k) : -100.0;
      REQUIRE(u == Approx(expect).margin(1e-9));
    }
  }
}

TEST_CASE("anti-windup: no integration while an end stop holds the finger", "[pid][antiwindup]") {
  // Set point -5 deg, below the stop at 0 deg where the finger sits: e = -5 for ever. From
  // I = 0: v(0) = P = -10 pushes into the stop. Conditional integration: I(k+1) = I(k) +
  // ar (0 - v(k)) with v(k) = -10 + I(k), so v(k) = -10 * 0.9^k -> 0: no duty into the stop.
  // Back-calculation alone keeps integrating bi e = -0.2 per sample: v settles where
  // ar (-v) = 0.2, at v = -2 (a stalled motor at 2 % duty).
  for (const bool conditional : {true, false}) {
    INFO("conditional integration " << conditional);
    PidParams p = hand_pi();
    p.stop_min = 0.0;
    p.conditional_integration = conditional;
    Pid pid(p);
    pid.reset(0.0, 0.0, 0.0);  // I = 0
    double u = 0;
    for (int k = 0; k < 400; ++k) {
      (void)pid.step(-5.0, 0.0, u);
      if (conditional) REQUIRE(u == Approx(-10.0 * std::pow(0.9, k)).margin(1e-9));
    }
    CHECK(u == Approx(conditional ? 0.0 : -2.0).margin(1e-9));
  }
  // Leaving the stop (the set point moves into the range) integrates again as usual.
  PidParams p = hand_pi();
  p.stop_min = 0.0;
  Pid pid(p);
  pid.reset(0.0, 0.0, 0.0);
  double u = 0;
  (void)pid.step(1.0, 0.0, u);  // P = 2 > 0: not into the stop; I += bi * 1
  CHECK(u == Approx(2.0));
  CHECK(pid.integral() == Approx(0.04).margin(1e-12));
}

TEST_CASE("anti-windup: when the actuator holds the finger the last integration is undone",
          "[pid][antiwindup]") {
  // step(w = 1, y = 0) from I = 0: P = 2, u = 2, I = bi = 0.04. The gateway's joint guard
  // applies 0: conditional integration undoes the 0.04, back-calculation adds ar (0 - 2) =
  // -0.2, so I = -0.2 (back-calculation alone: 0.04 - 0.2 = -0.16). A clamp to a non-zero
  // duty is left to back-calculation: I = 0.04 + ar (1 - 2) = -0.06.
  for (const bool conditional : {true, false}) {
    PidParams p = hand_pi();
    p.conditional_integration = conditional;
    Pid pid(p);
    pid.reset(0.0, 0.0, 0.0);
    double u = 0;
    (void)pid.step(1.0, 0.0, u);
    REQUIRE(u == Approx(2.0));
    REQUIRE(pid.integral() == Approx(0.04).margin(1e-12));
    pid.set_applied_output(0.0);
    CHECK(pid.integral() == Approx(conditional ? -0.2 : -0.16).margin(1e-12));
  }
  Pid pid(hand_pi());
  pid.reset(0.0, 0.0, 0.0);
  double u = 0;
  (void)pid.step(1.0, 0.0, u);
  pid.set_applied_output(1.0);
  CHECK(pid.integral() == Approx(-0.06).margin(1e-12));
}

TEST_CASE("PID stop configuration is validated", "[pid][antiwindup]") {
  PidParams p;
  p.stop_min = 10.0;
  p.stop_max = 5.0;
  CHECK_THROWS_WITH(Pid(p), Catch::Matchers::Contains("stop_min"));
  p.stop_min = NAN;
  CHECK_THROWS_AS(Pid(p), digitus::ConfigError);
}
