// The node's behaviour, tick by tick: intents, measured state, script, windows.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "digitus/common/error.hpp"
#include "digitus/trajectory/generator.hpp"

using namespace digitus::trajectory;

namespace {
constexpr std::size_t kIndex = 1;
constexpr int kOpen = 0, kPower = 1;
}  // namespace

TEST_CASE("a scripted power grasp gives the paper's ramp with 20 future set points",
          "[generator]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  const GeneratorConfig cfg = make_generator_config(lib);
  TrajectoryGenerator gen(lib, cfg, parse_script("2.5,power\n", ScriptFormat::kCsv, lib));
  TickOutput out;
  for (std::int64_t k = 0; k < 400; ++k) {
    REQUIRE(gen.tick(k, out) == TickStatus::kOk);
    REQUIRE(out.n == 24);  // w(k) + 20 for the controller + 3 ticks of alignment slack
    REQUIRE(out.tick == k);
    REQUIRE(out.dt == 0.01);
    for (int i = 0; i < out.n; ++i) {
      const double t = static_cast<double>(k + i) * 0.01;
      REQUIRE(out.w[kIndex][static_cast<std::size_t>(i)] ==
              Approx(std::clamp(100.0 * (t - 2.5), 0.0, 100.0)).margin(1e-9));
    }
  }
  CHECK(gen.script_finished());
}

TEST_CASE("an intent change mid-motion replans without a jump", "[generator]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryGenerator gen(lib, make_generator_config(lib));
  TickOutput out;
  double prev = 0.0, max_step = 0.0;
  for (std::int64_t k = 0; k < 300; ++k) {
    if (k == 10) gen.on_intent(kPower, 0.9);
    if (k == 20) gen.on_intent(kPower, 0.9);  // repeated: no-op
    if (k == 60) gen.on_intent(kOpen, 0.9);   // mid-ramp (linear 100 deg/s, at 50 deg)
    REQUIRE(gen.tick(k, out) == TickStatus::kOk);
    const double w0 = out.w[kIndex][0];
    gen.on_state(kIndex, w0);  // perfect tracking
    if (k > 0) max_step = std::max(max_step, std::fabs(w0 - prev));
    prev = w0;
    if (k == 60) CHECK(out.flags[kIndex].has(WindowFlag::kReplanned));
  }
  CHECK(out.w[kIndex][0] == Approx(0.0).margin(1e-9));
  // Power's linear ramp moves 1 deg a sample; the open min-jerk move from 50 deg picks up the
  // ramp's velocity and stays below 2 deg a sample (bound with margin).
  CHECK(max_step < 2.0);
}

TEST_CASE("low-confidence and unknown intents change nothing - bad states fall back to the plan",
          "[generator]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  GeneratorConfig cfg = make_generator_config(lib);
  cfg.min_confidence = 0.6;
  TrajectoryGenerator gen(lib, cfg);
  TickOutput out;
  gen.on_intent(kPower, 0.5);
  CHECK(gen.tick(0, out) == TickStatus::kIntentIgnored);
  gen.on_intent(42, 1.0);
  CHECK(gen.tick(1, out) == TickStatus::kUnknownGrasp);
  CHECK(gen.planner().active_grasp() == TrajectoryPlanner::kNoGrasp);
  gen.on_state(kIndex, std::nan(""));
  gen.on_intent(kPower, 0.7);
  CHECK(gen.tick(2, out) == TickStatus::kInvalidState);
  CHECK(gen.planner().active_grasp() == static_cast<std::size_t>(kPower));
  CHECK(std::all_of(out.w[kIndex].begin(), out.w[kIndex].begin() + out.n,
                    [](double x) { return std::isfinite(x); }));
}

TEST_CASE("opening a blocked finger starts from its measured angle", "[generator]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryGenerator gen(lib, make_generator_config(lib));
  TickOutput out;
  gen.on_intent(kPower, 1.0);
  for (std::int64_t k = 0; k < 200; ++k) (void)gen.tick(k, out);
  REQUIRE(out.w[kIndex][0] == Approx(100.0));
  gen.on_state(kIndex, 55.0);  // an object stopped the index at 55 deg
  gen.on_intent(kOpen, 1.0);
  REQUIRE(gen.tick(200, out) == TickStatus::kOk);
  CHECK(out.w[kIndex][0] == Approx(55.0));
  CHECK(out.w[2][0] == Approx(100.0));  // middle: no measurement, continues from the plan
}

TEST_CASE("generator settings are validated with the field name", "[generator]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  GeneratorConfig cfg = make_generator_config(lib);
  cfg.window = 65;
  CHECK_THROWS_WITH(TrajectoryGenerator(lib, cfg), Catch::Matchers::Contains("window = 65"));
  cfg = make_generator_config(lib);
  cfg.ts = 0.0;
  CHECK_THROWS_AS(TrajectoryGenerator(lib, cfg), digitus::ConfigError);
  cfg = make_generator_config(lib);
  cfg.planner.limits[3] = JointLimits{10, 5};
  CHECK_THROWS_WITH(TrajectoryGenerator(lib, cfg), Catch::Matchers::Contains("limits.ring"));
}

TEST_CASE("the shipped trajectory config is the built-in default - bad keys name the line",
          "[generator]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  const GeneratorConfig c = load_generator_config(
      std::string(DIGITUS_SOURCE_DIR) + "/trajectory/config/trajectory.yaml", lib);
  const GeneratorConfig d = make_generator_config(lib);
  CHECK(c.ts == d.ts);
  CHECK(c.window == d.window);
  CHECK(c.min_confidence == d.min_confidence);
  CHECK(c.script_lookahead_s == d.script_lookahead_s);
  CHECK(c.planner.replan_tolerance_deg == d.planner.replan_tolerance_deg);
  CHECK(c.planner.replan_tolerance_moving_deg == d.planner.replan_tolerance_moving_deg);
  CHECK(c.planner.initial_deg == d.planner.initial_deg);
  CHECK(generator_config_from_yaml("ts: 0.001\nwindow: 64\n", lib).window == 64);
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(generator_config_from_yaml("ts: 0.01\nspeed: 2\n", lib, "t.yaml"),
                    Contains("t.yaml:2") && Contains("unknown key 'speed'"));
  CHECK_THROWS_WITH(generator_config_from_yaml("window: 80\n", lib, "t.yaml"),
                    Contains("t.yaml:1") && Contains("[1, 64]"));
  CHECK_THROWS_WITH(generator_config_from_yaml("\nts: fast\n", lib, "t.yaml"),
                    Contains("t.yaml:2") && Contains("ts must be a finite number"));
  CHECK_THROWS_WITH(generator_config_from_yaml("initial_deg: {index: 200}\n", lib, "t.yaml"),
                    Contains("t.yaml:1") && Contains("initial_deg.index"));
  CHECK_THROWS_WITH(generator_config_from_yaml("ts: 5\n", lib, "t.yaml"),
                    Contains("t.yaml:1") && Contains("allowed [0.001, 1]"));
  CHECK_THROWS_AS(load_generator_config("/nonexistent.yaml", lib), digitus::FileError);
}
