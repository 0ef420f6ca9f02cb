// The paper's claims on the seed-ramp test, checked on the simulated finger (section 4.2).
#include <catch2/catch.hpp>

#include <cmath>

#include "digitus/common/fp.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/sim/closed_loop.hpp"
#include "digitus/sim/identify.hpp"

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

TEST_CASE("per-phase IAE and energy add up to the whole run's, computed independently",
          "[sim][phases]") {
  const auto sc = sim::seed_ramp();
  for (const auto kind : {ControllerKind::kPid, ControllerKind::kGpcPreview}) {
    const auto r = run(sc, kind);
    INFO(r.controller);
    REQUIRE(r.phases.size() == 5);
    // The phases tile the run: rest 0-2.5 s, ramp up 2.5-3.5, hold 3.5-13.4, ramp down
    // 13.4-14.4, rest 14.4-16 (the last tick included) at 10 ms.
    const int expect_ticks[5] = {250, 100, 990, 100, 161};
    int ticks = 0;
    double iae = 0, energy = 0;
    for (std::size_t i = 0; i < 5; ++i) {
      CHECK(r.phases[i].ticks == expect_ticks[i]);
      ticks += r.phases[i].ticks;
      iae += r.phases[i].iae;
      energy += r.phases[i].energy_j;
    }
    CHECK(ticks == static_cast<int>(r.t.size()));
    // Independent: IAE from the logged w and y, energy from the plant's own counter.
    double iae_direct = 0;
    for (std::size_t k = 0; k < r.t.size(); ++k) iae_direct += std::abs(r.w[k] - r.y[k]) * sc.ts;
    CHECK(iae == Approx(iae_direct).epsilon(1e-12));
    CHECK(energy == Approx(r.energy_j).epsilon(1e-9));
    CHECK(r.energy_j > 0);
    // The hold phase by hand: its IAE from the samples 3.5 s <= t < 13.4 s.
    double iae_hold = 0;
    for (std::size_t k = 0; k < r.t.size(); ++k)
      if (r.t[k] >= 3.5 - 1e-9 && r.t[k] < 13.4 - 1e-9)
        iae_hold += std::abs(r.w[k] - r.y[k]) * sc.ts;
    CHECK(r.phases[2].name == "hold");
    CHECK(r.phases[2].iae == Approx(iae_hold).epsilon(1e-12));
  }
}

TEST_CASE("seed ramp: with the stops known, the PID no longer holds full duty at the open stop",
          "[sim][antiwindup]") {
  // Issue 12: from 14.4 s the ZN PID held -100 % at the 0 deg stop with the error exactly 0
  // (its integrator wound up on the ramp down and a zero error cannot unwind it).
  const auto sc = sim::seed_ramp();
  const auto model =
      sim::plant_linear_model(index_finger(), plant_sim::Posture::kPalmPerpendicular, sc.ts);
  controller::ControllerConfig stops;
  stops.stop_min_deg = sim::encoder_reading(index_finger(), index_finger().min_deg);
  stops.stop_max_deg = sim::encoder_reading(index_finger(), index_finger().max_deg);
  CHECK(stops.stop_min_deg == 0.0);
  CHECK(stops.stop_max_deg == Approx(76 * 1.44));  // 110 deg reads as count 76
  const auto unknown = sim::run_closed_loop(sc, ControllerKind::kPid, model, {}, index_finger());
  const auto known = sim::run_closed_loop(sc, ControllerKind::kPid, model, stops, index_finger());
  const double tail_unknown = unknown.phases[4].energy_j, tail_known = known.phases[4].energy_j;
  INFO("rest_end energy: stops unknown " << tail_unknown << " J, known " << tail_known << " J");
  CHECK(unknown.u.back() == -100.0);  // the artifact, still there without the stops
  CHECK(known.u.back() == Approx(0.0).margin(1e-9));
  CHECK(tail_known < 0.05 * tail_unknown);
  // Tracking is not what paid for it: the same IAE to 10 %.
  CHECK(known.metrics.iae == Approx(unknown.metrics.iae).epsilon(0.1));
}

TEST_CASE("seed ramp: the quantization-aware GPC holds without a limit cycle",
          "[sim][quantization]") {
  // On the simulated finger (stiction, 250-count encoder), designed on the model identified
  // from the PRBS experiment, as digitus-sim does by default. Before: the GPC cycles between
  // two counts at hold, |u - mean| ~ 5 %. After (GpcParams::quantization = one count): over
  // the settled hold (4.5-13.0 s) |u| stays within 1 % of its mean, and the hold phase
  // (3.5-13.4 s) draws at least 5x less energy. (On the plant's linear model the finger
  // first creeps one count, breaking stiction once, until 5.7 s: docs/architecture.md.)
  const auto sc = sim::seed_ramp();
  const auto model = sim::identify_finger(index_finger(), sim::IdentifyExperiment{}).model;
  controller::ControllerConfig aware;
  aware.gpc.quantization = 360.0 / index_finger().counts_per_turn;
  for (const auto kind : {ControllerKind::kGpc, ControllerKind::kGpcPreview}) {
    const auto before = sim::run_closed_loop(sc, kind, model, {}, index_finger());
    const auto after = sim::run_closed_loop(sc, kind, model, aware, index_finger());
    // The amplitude, from the samples themselves.
    auto amplitude = [&](const sim::RunResult& r) {
      double mean = 0;
      int n = 0;
      for (std::size_t k = 0; k < r.t.size(); ++k)
        if (r.t[k] >= 4.5 - 1e-9 && r.t[k] < 13.0 - 1e-9) mean += r.u[k], ++n;
      mean /= n;
      double dev = 0;
      for (std::size_t k = 0; k < r.t.size(); ++k)
        if (r.t[k] >= 4.5 - 1e-9 && r.t[k] < 13.0 - 1e-9)
          dev = std::max(dev, std::abs(r.u[k] - mean));
      return dev;
    };
    INFO(before.controller << ": amplitude before " << amplitude(before) << " after "
                           << amplitude(after) << "; hold energy before "
                           << before.phases[2].energy_j << " J after " << after.phases[2].energy_j
                           << " J");
    CHECK(amplitude(before) > 2.0);  // the limit cycle is there without the option
    CHECK(amplitude(after) <= 1.0);
    CHECK(after.steady_hold.u_max_dev == Approx(amplitude(after)).margin(1e-12));
    CHECK(after.phases[2].energy_j * 5.0 <= before.phases[2].energy_j);
    // And the tracking does not suffer: hold IAE no worse than before (+5 %).
    CHECK(after.phases[2].iae <= 1.05 * before.phases[2].iae);
  }
}
