// The paper's claims on the seed-ramp test, checked on the simulated finger (section 4.2).
#include <catch2/catch.hpp>

#include <cmath>

#include "digitus/common/fp.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/sim/closed_loop.hpp"

using namespace digitus;
using controller::ControllerKind;

namespace {
const plant_sim::FingerParams& index_finger() {
  static const plant_sim::FingerParams fp = plant_sim::default_hand_params().fingers[1];
  return fp;
}
sim::RunResult run(const sim::Scenario& sc, ControllerKind k) {
  const auto model =
      sim::plant_linear_model(index_finger(), plant_sim::Posture::kPalmPerpendicular, sc.ts);
  return sim::run_closed_loop(sc, k, model, {}, index_finger());
}
double mean_abs_error(const sim::RunResult& r, double t0, double t1) {
  double s = 0;
  int n = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (r.t[k] >= t0 && r.t[k] <= t1) {
      s += std::abs(r.w[k] - r.y_true[k]);
      ++n;
    }
  }
  return s / n;
}
}  // namespace

TEST_CASE("seed ramp: GPC with preview moves before the set point, GPC without cannot", "[sim]") {
  const auto sc = sim::seed_ramp();
  const auto preview = run(sc, ControllerKind::kGpcPreview);
  const auto plain = run(sc, ControllerKind::kGpc);
  CHECK(preview.metrics.lead_s > 0);
  CHECK(plain.metrics.lead_s <= 0);
  // Preview shortens the lag on the ramps: far less error over the rise (2.5-4 s).
  CHECK(mean_abs_error(preview, 2.5, 4.0) < 0.5 * mean_abs_error(plain, 2.5, 4.0));
}

TEST_CASE("seed ramp: GPC uses less energy than the Ziegler-Nichols PID", "[sim]") {
  const auto sc = sim::seed_ramp();
  const auto preview = run(sc, ControllerKind::kGpcPreview);
  const auto pid = run(sc, ControllerKind::kPid);
  CHECK(preview.energy_j < pid.energy_j);
  CHECK(preview.energy_j > 0);
}

TEST_CASE("GPC is offset-free under a constant load on the finger", "[sim]") {
  const auto sc = sim::make_scenario("load-disturbance");
  const auto r = run(sc, ControllerKind::kGpc);
  // Holding 100 deg with the load on (from 7 s): the true angle stays within one encoder
  // count (1.44 deg) of the set point on average, the best a 250-count encoder allows.
  CHECK(mean_abs_error(r, 9.0, 13.3) < 360.0 / 250.0);
}

TEST_CASE("the closed loop is deterministic", "[sim]") {
  const auto sc = sim::make_scenario("noise");
  const auto a = run(sc, ControllerKind::kGpcPreview);
  const auto b = run(sc, ControllerKind::kGpcPreview);
  REQUIRE(a.y.size() == b.y.size());
  for (std::size_t k = 0; k < a.y.size(); ++k) {
    REQUIRE(a.y[k] == b.y[k]);
    REQUIRE(a.u[k] == b.u[k]);
  }
}

TEST_CASE("profile interpolates its breakpoints", "[sim]") {
  const auto sc = sim::seed_ramp();
  CHECK(sc.reference.at(0.0) == 0.0);
  CHECK(sc.reference.at(3.0) == Approx(50.0));
  CHECK(sc.reference.at(10.0) == Approx(100.0));
  CHECK(sc.reference.at(13.9) == Approx(50.0));
  CHECK(sc.reference.at(20.0) == Approx(0.0));
  CHECK(sc.ticks() == 1601);
}

TEST_CASE("with the gateway's limits, applied duties obey them and the law continues from them",
          "[sim]") {
  const auto sc = sim::seed_ramp();
  const auto model =
      sim::plant_linear_model(index_finger(), plant_sim::Posture::kPalmPerpendicular, sc.ts);
  sim::RunOptions wide;  // limits that never act: the run equals the one without
  wide.gateway_limits = controller::DutyLimits{100.0, 200.0, false, -1e9, 1e9};
  const auto free_run = sim::run_closed_loop(sc, ControllerKind::kPid, model, {}, index_finger());
  const auto wide_run =
      sim::run_closed_loop(sc, ControllerKind::kPid, model, {}, index_finger(), wide);
  REQUIRE(free_run.u == wide_run.u);
  REQUIRE(free_run.y == wide_run.y);

  sim::RunOptions tight;
  tight.gateway_limits = controller::DutyLimits{100.0, 2.0, true, 0.0, 110.0};
  const auto r =
      sim::run_closed_loop(sc, ControllerKind::kGpcPreview, model, {}, index_finger(), tight);
  const auto gpc_free =
      sim::run_closed_loop(sc, ControllerKind::kGpcPreview, model, {}, index_finger());
  double prev = 0.0;
  int limited = 0;
  for (std::size_t k = 0; k < r.u.size(); ++k) {
    // At most 2 %/tick, except the guard's cut to 0 at a stop (zero duty is always safe).
    if (r.u[k] != 0.0) REQUIRE(std::abs(r.u[k] - prev) <= 2.0 + 1e-12);
    if (r.y[k] <= 0.0) REQUIRE(r.u[k] >= 0.0);  // never pushed into the open stop
    limited += std::abs(gpc_free.u[k] - r.u[k]) > 1e-9 ? 1 : 0;
    prev = r.u[k];
  }
  CHECK(limited > 100);  // the limit acted
  // The law ran on what was applied: slower on the ramps, but it settles at the hold (no
  // wind-up) and returns to the open stop.
  INFO("hold error " << mean_abs_error(r, 8.0, 13.0) << " limited " << limited);
  CHECK(mean_abs_error(r, 8.0, 13.0) < 2.0);
  CHECK(std::abs(r.y.back()) < 3.0);
}

#if defined(__x86_64__) || defined(__SSE2__) || defined(__aarch64__)
TEST_CASE("flush_subnormals_to_zero: a subnormal result becomes 0, normal ones are kept", "[sim]") {
  volatile double tiny = 1e-300;
  const double before = tiny * 1e-10;  // 1e-310: subnormal
  CHECK(before > 0.0);
  flush_subnormals_to_zero();
  const double after = tiny * 1e-10;
  CHECK(after == 0.0);
  CHECK((tiny * 1e-5) / 1e-305 == Approx(1.0));  // still a normal number
}
#endif
