// The planner: windows against closed forms, preview of future motion, replanning continuity,
// joint limits, measured-state replans, and the request rules.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "digitus/trajectory/planner.hpp"

using namespace digitus::trajectory;

namespace {
constexpr double kTs = 0.01;
constexpr std::size_t kIndex = 1, kThumb = 0;
const FingerArray kZero{};

double min_jerk_closed(double x0, double x1, double s) {
  s = std::clamp(s, 0.0, 1.0);
  return x0 + (x1 - x0) * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
}

// A small library for targeted tests: "fast" drives the index to its limit quickly.
GraspLibrary test_library() {
  std::string y = "grasps:\n";
  for (const char* g :
       {"open", "power", "spherical", "tripod", "pinch", "lateral", "hook", "point"}) {
    const bool open = std::string(g) == "open";
    y += std::string("  ") + g + ":\n    profile: minimum_jerk\n    duration_s: 1.0\n" +
         (open ? "    target_deg: {thumb: 0, index: 0, middle: 0, ring: 0, little: 0, "
                 "thumb_abduction: 0}\n"
               : "    target_deg: {thumb: 40, index: 100, middle: 100, ring: 100, little: 90, "
                 "thumb_abduction: 60}\n");
  }
  y += "  fast:\n    profile: linear\n    duration_s: 0.2\n"
       "    target_deg: {thumb: 90, index: 110, middle: 110, ring: 110, little: 100, "
       "thumb_abduction: 90}\n"
       "  near_limit:\n    profile: minimum_jerk\n    duration_s: 1.0\n"
       "    target_deg: {thumb: 85, index: 105, middle: 105, ring: 105, little: 95, "
       "thumb_abduction: 85}\n"
       "  ramp_lin:\n    profile: linear\n    duration_s: 1.0\n"
       "    target_deg: {thumb: 50, index: 100, middle: 100, ring: 100, little: 90, "
       "thumb_abduction: 50}\n";
  return GraspLibrary::from_yaml(y, "test");
}

std::vector<double> window(const TrajectoryPlanner& p, std::size_t f, std::int64_t tick, int n,
                           WindowFlags* flags = nullptr) {
  std::vector<double> w(static_cast<std::size_t>(n));
  const WindowFlags fl = p.window(f, tick, kTs, n, w.data());
  REQUIRE(fl.ok());
  if (flags) *flags = fl;
  return w;
}

// The set point of one finger at every tick in [k_begin, k_end), via 1-sample windows.
std::vector<double> trace(const TrajectoryPlanner& p, std::size_t f, int k_begin, int k_end) {
  std::vector<double> out;
  for (int k = k_begin; k < k_end; ++k) out.push_back(window(p, f, k, 1)[0]);
  return out;
}
}  // namespace

TEST_CASE("power from rest reproduces the paper's seed ramp in every window", "[planner]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("power", 2.5, kZero) == RequestStatus::kStarted);
  for (int k = 200; k < 400; ++k) {
    const auto w = window(p, kIndex, k, 21);
    for (int i = 0; i < 21; ++i) {
      const double t = (k + i) * kTs;
      const double expect = std::clamp(100.0 * (t - 2.5), 0.0, 100.0);  // 0 -> 100 deg in 1 s
      REQUIRE(w[static_cast<std::size_t>(i)] == Approx(expect).margin(1e-9));
    }
  }
}

TEST_CASE("windows show motion scheduled in the future before it starts", "[planner]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("spherical", 3.0, kZero) == RequestStatus::kStarted);
  // At tick 285 (t = 2.85 s) nothing moves yet, but w(k+16..k+20) already rise.
  WindowFlags fl;
  const auto w = window(p, kIndex, 285, 21, &fl);
  CHECK(w[0] == 0.0);
  CHECK(w[15] == 0.0);  // t = 3.00: start of the transition
  const double target = lib.at(*lib.find("spherical")).target_deg[kIndex];
  for (int i = 16; i < 21; ++i) {
    const double s = ((285 + i) * kTs - 3.0) / 1.0;
    CHECK(w[static_cast<std::size_t>(i)] == Approx(min_jerk_closed(0, target, s)).margin(1e-9));
    CHECK(w[static_cast<std::size_t>(i)] > 0.0);
  }
  CHECK(fl.has(WindowFlag::kPending));
  CHECK_FALSE(fl.has(WindowFlag::kMoving));
  CHECK_FALSE(fl.has(WindowFlag::kHolding));
  // The thumb is delayed by 0.2 s: still flat in this window.
  WindowFlags thumb_fl;
  const auto wt = window(p, kThumb, 285, 21, &thumb_fl);
  CHECK(std::all_of(wt.begin(), wt.end(), [](double x) { return x == 0.0; }));
  CHECK(thumb_fl.has(WindowFlag::kHolding));
  // Mid-motion and after arrival.
  CHECK(window(p, kIndex, 350, 21, &fl)[0] > 0.0);
  CHECK(fl.has(WindowFlag::kMoving));
  CHECK(window(p, kIndex, 500, 21, &fl)[20] == Approx(target));
  CHECK(fl.has(WindowFlag::kHolding));
}

TEST_CASE("per-finger delays hold the finger, then run the profile", "[planner]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("power", 1.0, kZero) == RequestStatus::kStarted);
  const GraspSpec& g = lib.at(*lib.find("power"));
  const double d = g.delay_s[kThumb];
  REQUIRE(d > 0.0);
  for (int k = 90; k < 260; ++k) {
    const double t = k * kTs;
    const double expect = std::clamp((t - 1.0 - d) / g.duration_s, 0.0, 1.0) * g.target_deg[kThumb];
    CHECK(window(p, kThumb, k, 1)[0] == Approx(expect).margin(1e-9));
  }
  CHECK(p.settle_time() == Approx(1.0 + g.total_time()));
}

TEST_CASE("a same-grasp request is a no-op - unknown grasps and bad input change nothing",
          "[planner]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("power", 1.0, kZero) == RequestStatus::kStarted);
  const auto before = trace(p, kIndex, 100, 300);
  FingerArray measured{};
  measured[kIndex] = 30.0;
  CHECK(p.request("power", 1.5, measured) == RequestStatus::kSameGrasp);
  CHECK(p.request("wave", 1.5, measured) == RequestStatus::kUnknownGrasp);
  CHECK(p.request(std::size_t{999}, 1.5, measured) == RequestStatus::kUnknownGrasp);
  CHECK(p.request("open", std::nan(""), measured) == RequestStatus::kInvalidInput);
  measured[2] = INFINITY;
  CHECK(p.request("open", 1.5, measured) == RequestStatus::kInvalidInput);
  CHECK(trace(p, kIndex, 100, 300) == before);
  CHECK(p.active_grasp() == *lib.find("power"));
  // Bad window arguments write nothing and say so.
  double out[4] = {-1, -1, -1, -1};
  CHECK_FALSE(p.window(6, 0, kTs, 4, out).ok());
  CHECK_FALSE(p.window(0, 0, 0.0, 4, out).ok());
  CHECK_FALSE(p.window(0, 0, kTs, 0, out).ok());
  CHECK_FALSE(p.window(0, 0, kTs, 4, nullptr).ok());
  CHECK(out[0] == -1);
}

TEST_CASE("replanning mid-motion is continuous in position and, for min-jerk, in velocity",
          "[planner]") {
  const GraspLibrary lib = test_library();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("power", 1.0, kZero) == RequestStatus::kStarted);  // min-jerk 0 -> 100 in 1 s
  const double t_switch = 1.43;
  // The measurement agrees with the plan (within tolerance): replan from the plan.
  FingerArray measured{};
  for (std::size_t f = 0; f < kFingerCount; ++f) measured[f] = p.state(f, t_switch).pos + 1.0;
  REQUIRE(p.request("open", t_switch, measured) == RequestStatus::kReplanned);

  // Bound on one sample's motion: the peak speed of the two min-jerk moves, 1.875 D / T,
  // closed form, times Ts, with a margin for the replanned quintic's extra speed.
  const double one_sample = 1.875 * 100.0 / 1.0 * kTs;
  const auto w = trace(p, kIndex, 100, 300);
  double max_step = 0.0;
  for (std::size_t i = 1; i < w.size(); ++i)
    max_step = std::max(max_step, std::fabs(w[i] - w[i - 1]));
  CHECK(max_step <= one_sample * 1.05);
  // The window that straddles the switch starts on the old plan and ends on the new one.
  WindowFlags fl;
  const auto ws = window(p, kIndex, 135, 21, &fl);
  CHECK(ws[0] == Approx(min_jerk_closed(0, 100, 0.35)).margin(1e-9));
  CHECK(fl.has(WindowFlag::kMoving));
  WindowFlags fl_after;
  (void)window(p, kIndex, 150, 21, &fl_after);
  CHECK(fl_after.has(WindowFlag::kReplanned));

  // Velocity from position differences only, either side of the switch.
  const double h = 1e-5;
  auto x = [&](double t) { return p.state(kIndex, t).pos; };
  const double v_left = (x(t_switch - h) - x(t_switch - 2 * h)) / h;
  const double v_right = (x(t_switch + 2 * h) - x(t_switch + h)) / h;
  const double v_closed =
      100.0 * (30 * 0.43 * 0.43 - 60 * std::pow(0.43, 3) + 30 * std::pow(0.43, 4));
  CHECK(v_left == Approx(v_closed).epsilon(1e-3));
  CHECK(v_right == Approx(v_left).epsilon(1e-3));
  // And the new move ends at rest on the new target.
  CHECK(x(t_switch + 1.0 + 1e-9) == Approx(0.0).margin(1e-9));
}

TEST_CASE("a linear replan is continuous in position (velocity steps, as documented)",
          "[planner]") {
  const GraspLibrary lib = test_library();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  auto x = [&](double t) { return p.state(kIndex, t).pos; };
  REQUIRE(p.request("ramp_lin", 0.0, kZero) == RequestStatus::kStarted);  // 100 deg/s
  SECTION("to a linear grasp: a new ramp from the current position") {
    REQUIRE(p.request_planned(*lib.find("fast"), 0.505) == RequestStatus::kReplanned);
    // fast: linear to 110 deg in 0.2 s, from 50.5 deg: (110 - 50.5)/0.2 deg/s, closed form.
    const double v_new = (110.0 - 50.5) / 0.2;
    const auto w = trace(p, kIndex, 0, 100);
    double max_step = 0.0;
    for (std::size_t i = 1; i < w.size(); ++i) {
      max_step = std::max(max_step, std::fabs(w[i] - w[i - 1]));
    }
    CHECK(max_step <= v_new * kTs + 1e-9);
    for (int k = 51; k <= 70; ++k) {
      CHECK(w[static_cast<std::size_t>(k)] ==
            Approx(50.5 + v_new * (k * kTs - 0.505)).margin(1e-9));
    }
    // The documented velocity step of a linear ramp: 100 -> v_new deg/s.
    const double h = 1e-5;
    CHECK((x(0.505 - h) - x(0.505 - 2 * h)) / h == Approx(100.0).epsilon(1e-6));
    CHECK((x(0.505 + 2 * h) - x(0.505 + h)) / h == Approx(v_new).epsilon(1e-6));
  }
  SECTION("to a minimum-jerk grasp: the quintic takes over the ramp's velocity") {
    REQUIRE(p.request_planned(*lib.find("open"), 0.505) == RequestStatus::kReplanned);
    const double h = 1e-5;
    const double v_left = (x(0.505 - h) - x(0.505 - 2 * h)) / h;
    const double v_right = (x(0.505 + 2 * h) - x(0.505 + h)) / h;
    CHECK(v_left == Approx(100.0).epsilon(1e-6));
    CHECK(v_right == Approx(v_left).epsilon(1e-3));
    CHECK(x(1.505 + 1e-9) == Approx(0.0).margin(1e-9));
  }
}

TEST_CASE("a replan far from the measurement starts from the measured angle", "[planner]") {
  const GraspLibrary lib = test_library();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("power", 0.0, kZero) == RequestStatus::kStarted);
  // At 2 s the plan holds 100 deg but the index is blocked by an object at 60 deg.
  FingerArray measured{};
  for (std::size_t f = 0; f < kFingerCount; ++f) measured[f] = p.state(f, 2.0).pos;
  measured[kIndex] = 60.0;
  REQUIRE(p.request("open", 2.0, measured) == RequestStatus::kStarted);
  CHECK(window(p, kIndex, 200, 1)[0] == Approx(60.0));
  for (int k = 200; k <= 300; ++k) {
    CHECK(window(p, kIndex, k, 1)[0] ==
          Approx(min_jerk_closed(60, 0, (k * kTs - 2.0))).margin(1e-9));
  }
  // The other fingers agree with their plan and continue from it.
  CHECK(window(p, 2, 200, 1)[0] == Approx(100.0));
}

TEST_CASE("mid-motion, a normal tracking lag keeps the plan - a large one takes the measurement",
          "[planner]") {
  const GraspLibrary lib = test_library();
  const PlannerConfig cfg = planner_config_for(lib);  // tolerances 5 deg (held), 20 deg (moving)
  const double t = 0.5;                               // power mid-way: plan at 50 deg
  const double plan = min_jerk_closed(0, 100, 0.5);
  for (const double lag : {10.0, 30.0}) {
    TrajectoryPlanner p(lib, cfg);
    REQUIRE(p.request("power", 0.0, kZero) == RequestStatus::kStarted);
    FingerArray measured{};
    for (std::size_t f = 0; f < kFingerCount; ++f) measured[f] = p.state(f, t).pos;
    measured[kIndex] = plan - lag;
    REQUIRE(p.request("open", t, measured) == RequestStatus::kReplanned);
    const double w0 = window(p, kIndex, 50, 1)[0];
    if (lag < cfg.replan_tolerance_moving_deg) {
      CHECK(w0 == Approx(plan));  // continuous
    } else {
      CHECK(w0 == Approx(plan - lag));  // from the measurement, at rest
      CHECK(p.state(kIndex, t + 1e-6).vel == Approx(0.0).margin(1e-3));
    }
  }
}

TEST_CASE("joint limits are never exceeded, even when a target or a replan overshoots",
          "[planner]") {
  const GraspLibrary lib = test_library();
  SECTION("targets outside the planner's limits are clamped") {
    PlannerConfig c = planner_config_for(lib);
    c.limits[kIndex] = JointLimits{5.0, 50.0};
    TrajectoryPlanner p(lib, c);
    REQUIRE(p.request("power", 0.0, kZero) == RequestStatus::kStarted);
    const auto w = trace(p, kIndex, -10, 300);
    CHECK(*std::max_element(w.begin(), w.end()) == Approx(50.0));
    CHECK(*std::min_element(w.begin(), w.end()) == Approx(5.0));  // initial 0 clamped to 5
  }
  SECTION("a min-jerk replan at speed toward a target near the limit is clamped") {
    TrajectoryPlanner p(lib, planner_config_for(lib));
    REQUIRE(p.request("fast", 0.0, kZero) == RequestStatus::kStarted);  // 550 deg/s
    REQUIRE(p.request_planned(*lib.find("near_limit"), 0.1) == RequestStatus::kReplanned);
    // Unclamped, the quintic from 55 deg at 550 deg/s overshoots 105 deg: it must hit 110.
    bool clamped = false;
    for (int k = 0; k < 200; ++k) {
      WindowFlags fl;
      const auto w = window(p, kIndex, k, 21, &fl);
      clamped = clamped || fl.has(WindowFlag::kClamped);
      for (double x : w) REQUIRE(x <= 110.0);
    }
    CHECK(clamped);
  }
  SECTION("seeded random request sequences stay within every finger's limits") {
    TrajectoryPlanner p(lib, planner_config_for(lib));
    std::mt19937 rng(12345);
    std::uniform_int_distribution<std::size_t> pick(0, lib.size() - 1);
    std::uniform_real_distribution<double> gap(0.02, 0.6);
    double t = 0.0;
    for (int r = 0; r < 60; ++r) {
      t += gap(rng);
      (void)p.request_planned(pick(rng), t);
    }
    for (std::size_t f = 0; f < kFingerCount; ++f) {
      const auto& l = lib.limits()[f];
      for (int k = 0; k < static_cast<int>(t / kTs) + 200; k += 7) {
        for (double x : window(p, f, k, 21)) {
          REQUIRE(x >= l.min_deg);
          REQUIRE(x <= l.max_deg);
        }
      }
    }
  }
}

TEST_CASE("a request replaces only the plan from its start time on", "[planner]") {
  const GraspLibrary lib = test_library();
  TrajectoryPlanner p(lib, planner_config_for(lib));
  REQUIRE(p.request("power", 1.0, kZero) == RequestStatus::kStarted);
  REQUIRE(p.request_planned(*lib.find("open"), 5.0) == RequestStatus::kStarted);
  // A later request issued for 3.0 s supersedes the pending open at 5.0 s.
  REQUIRE(p.request_planned(*lib.find("hook"), 3.0) == RequestStatus::kStarted);
  CHECK(window(p, kIndex, 250, 1)[0] == Approx(100.0));  // power, untouched before 3 s
  CHECK(window(p, kIndex, 700, 1)[0] == Approx(100.0));  // hook target, not open
  CHECK(p.active_grasp() == *lib.find("hook"));
}
