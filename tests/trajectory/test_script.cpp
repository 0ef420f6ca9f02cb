// Scripted grasp sequences: parsing (with line numbers in errors) and feeding the planner.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/trajectory/script.hpp"

using namespace digitus::trajectory;
using Catch::Matchers::Contains;

namespace {
void expect_error(const std::string& text, ScriptFormat fmt, const std::string& a,
                  const std::string& b) {
  const GraspLibrary lib = GraspLibrary::defaults();
  try {
    (void)parse_script(text, fmt, lib, "s.csv");
    FAIL("no ConfigError for:\n" << text);
  } catch (const digitus::ConfigError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Contains(a));
    CHECK_THAT(e.what(), Contains(b));
  }
}
}  // namespace

TEST_CASE("CSV scripts parse with header, comments and aliases", "[script]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  const auto ev =
      parse_script("# a demo\ntime_s,grasp\n0.5, power   # close\n\n3.0,rest\n4.25 ,tripod\n",
                   ScriptFormat::kCsv, lib);
  REQUIRE(ev.size() == 3);
  CHECK(ev[0].t_s == 0.5);
  CHECK(ev[0].grasp == *lib.find("power"));
  CHECK(ev[0].line == 3);
  CHECK(ev[1].grasp == *lib.find("open"));
  CHECK(ev[2].t_s == 4.25);
  CHECK(ev[2].line == 6);
}

TEST_CASE("YAML scripts parse", "[script]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  const auto ev =
      parse_script("- {t: 0, grasp: pinch}\n- {t: 1.5, grasp: open}\n", ScriptFormat::kYaml, lib);
  REQUIRE(ev.size() == 2);
  CHECK(ev[1].t_s == 1.5);
  CHECK(ev[1].line == 2);
  CHECK(ev[0].grasp == *lib.find("pinch"));
}

TEST_CASE("script errors name the line and what is allowed", "[script]") {
  expect_error("0.0,open\n1.0,power\nabc,open\n", ScriptFormat::kCsv, "s.csv:3", "not a number");
  expect_error("0.0,open\n\n1.0,wave\n", ScriptFormat::kCsv, "s.csv:3", "unknown grasp 'wave'");
  expect_error("0.0,open\n2.0,power\n1.0,open\n", ScriptFormat::kCsv, "s.csv:3",
               "strictly increase");
  expect_error("-1,open\n", ScriptFormat::kCsv, "s.csv:1", "negative");
  expect_error("0.0;open\n", ScriptFormat::kCsv, "s.csv:1", "time_s,grasp");
  expect_error("0.0,open,1\n", ScriptFormat::kCsv, "s.csv:1", "two comma-separated");
  expect_error("- {t: 0, grasp: open}\n- {t: 1, grasp: open, speed: 2}\n", ScriptFormat::kYaml,
               "s.csv:2", "unknown key 'speed'");
  expect_error("- {t: 0, grasp: open}\n- {t: x, grasp: open}\n", ScriptFormat::kYaml, "s.csv:2",
               "t must be a number");
  expect_error("- {t: 0}\n", ScriptFormat::kYaml, "s.csv:1", "both t and grasp");
}

TEST_CASE("load_script picks the format from the extension", "[script]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_traj_script.csv";
  {
    std::ofstream out(path);
    out << "0.0,open\n1.0,power\n";
  }
  CHECK(load_script(path, lib).size() == 2);
  std::remove(path.c_str());
  CHECK_THROWS_AS(load_script(path, lib), digitus::FileError);
  CHECK_THROWS_AS(load_script("script.txt", lib), digitus::ConfigError);
}

TEST_CASE("ScriptedIntent requests events ahead so windows preview them", "[script]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner planner(lib, planner_config_for(lib));
  const double ts = 0.01;
  const int n = 21;
  ScriptedIntent script(parse_script("1.0,power\n3.0,open\n", ScriptFormat::kCsv, lib),
                        (n - 1) * ts);
  const FingerArray measured{};
  double w[n];
  int issued = 0;
  bool previewed = false;
  for (int k = 0; k <= 100; ++k) {
    issued += script.advance(k * ts, planner, measured);
    WindowFlags fl = planner.window(1, k, ts, n, w);
    REQUIRE(fl.ok());
    if (k < 100) {
      CHECK(w[0] == 0.0);  // nothing moves before 1.0 s
    }
    if (k >= 81 && k < 100) {
      CHECK(fl.has(WindowFlag::kPending));
      CHECK(w[n - 1] > 0.0);  // ...but the window already shows the ramp
      previewed = true;
    }
  }
  CHECK(previewed);
  CHECK(issued == 1);  // the open at 3.0 s is not due yet (lookahead 0.2 s)
  CHECK_FALSE(script.finished());
  for (int k = 101; k <= 300; ++k) issued += script.advance(k * ts, planner, measured);
  CHECK(issued == 2);
  CHECK(script.finished());
}
