// The grasp library: the shipped YAML, the embedded default, and load-time errors.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/trajectory/grasp_library.hpp"

using namespace digitus::trajectory;
using Catch::Matchers::Contains;

namespace {
const std::string kShipped = std::string(DIGITUS_SOURCE_DIR) + "/trajectory/config/grasps.yaml";

// A minimal valid library; `extra` lines are appended under the given grasp.
std::string minimal_yaml(const std::string& power_extra = "", const std::string& top_extra = "") {
  std::string s = top_extra + "grasps:\n";
  for (const char* g :
       {"open", "power", "spherical", "tripod", "pinch", "lateral", "hook", "point"}) {
    s += std::string("  ") + g +
         ":\n"
         "    profile: minimum_jerk\n"
         "    duration_s: 1.0\n"
         "    target_deg: {thumb: 10, index: 20, middle: 30, ring: 40, little: 50, "
         "thumb_abduction: 60}\n";
    if (std::string(g) == "power") s += power_extra;
  }
  return s;
}

void expect_config_error(const std::string& yaml, const std::string& a, const std::string& b,
                         const std::string& c = "") {
  try {
    (void)GraspLibrary::from_yaml(yaml, "g.yaml");
    FAIL("no ConfigError for:\n" << yaml);
  } catch (const digitus::ConfigError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK_THAT(m, Contains(a));
    CHECK_THAT(m, Contains(b));
    if (!c.empty()) CHECK_THAT(m, Contains(c));
  }
}
}  // namespace

TEST_CASE("every grasp in the shipped YAML loads and lies within the joint limits", "[grasps]") {
  const GraspLibrary lib = GraspLibrary::load_file(kShipped);
  REQUIRE(lib.size() >= 8);
  // The intent side's ids (docs/architecture.md: GraspIntent carries the id).
  for (int id = 0; id < 8; ++id) {
    CHECK(lib.at(static_cast<std::size_t>(id)).name == canonical_grasp_name(id));
  }
  // End stops of the simulated hand (plant_sim defaults), written out independently.
  const double max_deg[kFingerCount] = {90, 110, 110, 110, 100, 90};
  for (const auto& g : lib.grasps()) {
    INFO(g.name);
    CHECK(g.duration_s > 0.0);
    for (std::size_t f = 0; f < kFingerCount; ++f) {
      CHECK(g.target_deg[f] >= 0.0);
      CHECK(g.target_deg[f] <= max_deg[f]);
      CHECK(lib.limits()[f].contains(g.target_deg[f]));
      CHECK(g.delay_s[f] >= 0.0);
    }
  }
  CHECK(lib.find("rest") == lib.find("open"));
  CHECK(lib.at(*lib.find("open")).target_deg == FingerArray{0, 0, 0, 0, 0, 0});
  // The paper's seed ramp: power moves the index 0 -> 100 deg linearly in 1 s.
  const GraspSpec& power = lib.at(*lib.find("power"));
  CHECK(power.profile == Profile::kLinear);
  CHECK(power.duration_s == 1.0);
  CHECK(power.target_deg[1] == 100.0);
  CHECK(power.delay_s[1] == 0.0);
}

TEST_CASE("the embedded default library is the shipped file", "[grasps]") {
  const GraspLibrary file = GraspLibrary::load_file(kShipped);
  const GraspLibrary emb = GraspLibrary::defaults();
  REQUIRE(emb.size() == file.size());
  for (std::size_t i = 0; i < emb.size(); ++i) {
    CHECK(emb.at(i).name == file.at(i).name);
    CHECK(emb.at(i).target_deg == file.at(i).target_deg);
    CHECK(emb.at(i).delay_s == file.at(i).delay_s);
    CHECK(emb.at(i).duration_s == file.at(i).duration_s);
    CHECK(emb.at(i).profile == file.at(i).profile);
  }
  CHECK(emb.name_list() == file.name_list());
}

TEST_CASE("a target outside the joint limits is a ConfigError with line, key and range",
          "[grasps]") {
  // Line 9 of minimal_yaml() is power's target_deg; index 130 > 110.
  std::string y = minimal_yaml();
  const auto pos = y.find("index: 20", y.find("power:"));
  y.replace(pos, 9, "index: 130");
  expect_config_error(y, "g.yaml:9", "grasps.power.target_deg.index = 130", "[0, 110]");
  // Custom limits apply.
  expect_config_error(minimal_yaml("", "joint_limits:\n  ring: {min_deg: 0, max_deg: 35}\n"),
                      "grasps.open.target_deg.ring = 40", "[0, 35]");
}

TEST_CASE("unknown keys, fingers, profiles and missing grasps are ConfigErrors", "[grasps]") {
  expect_config_error(minimal_yaml("    speed: 3\n"), "g.yaml:10", "unknown key 'speed'",
                      "allowed: profile, duration_s, target_deg, delay_s");
  expect_config_error(minimal_yaml("    delay_s: {pinky: 0.1}\n"), "unknown finger 'pinky'",
                      "thumb_abduction");
  expect_config_error(minimal_yaml("    delay_s: {thumb: -0.1}\n"), "grasps.power.delay_s.thumb",
                      "allowed [0, 5]");
  expect_config_error(minimal_yaml("", "colour: red\n"), "g.yaml:1", "unknown top-level key");
  std::string y = minimal_yaml();
  y.replace(y.find("minimum_jerk"), 12, "cubic");
  expect_config_error(y, "g.yaml:3", "grasps.open.profile = 'cubic'", "linear, minimum_jerk");
  std::string no_hook = minimal_yaml();
  no_hook.replace(no_hook.find("  hook:"), 7, "  hooks:");
  expect_config_error(no_hook, "missing", "hook");
  std::string missing_finger = minimal_yaml();
  missing_finger.replace(missing_finger.find(", thumb_abduction: 60"), 21, "");
  expect_config_error(missing_finger, "grasps.open.target_deg.thumb_abduction", "missing");
  expect_config_error(minimal_yaml("", "joint_limits:\n  index: {min_deg: 50, max_deg: 10}\n"),
                      "joint_limits.index", "must be > min_deg");
  expect_config_error(minimal_yaml() + "aliases:\n  rest: nothing\n", "aliases.rest",
                      "not a grasp");
  expect_config_error("grasps: [1, 2\n", "g.yaml", "YAML syntax error");
}

TEST_CASE("a missing library file is a FileError", "[grasps]") {
  CHECK_THROWS_AS(GraspLibrary::load_file("/nonexistent/grasps.yaml"), digitus::FileError);
  CHECK_THROWS_AS(GraspLibrary::defaults().index_of("wave"), digitus::ConfigError);
}
