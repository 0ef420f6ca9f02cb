// Set-point files and their replay by the generator (trajectory/setpoints.hpp).
#include <catch2/catch.hpp>

#include <string>

#include "digitus/common/error.hpp"
#include "digitus/trajectory/generator.hpp"
#include "digitus/trajectory/setpoints.hpp"

using namespace digitus;
using namespace digitus::trajectory;

namespace {
std::string error_of(const std::string& text) {
  try {
    (void)parse_setpoints(text, "sp.csv");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("breakpoints interpolate linearly and hold outside", "[setpoints]") {
  const Breakpoints b{{{1.0, 10.0}, {3.0, 50.0}, {4.0, 50.0}}};
  CHECK(b.at(0.0) == 10.0);
  CHECK(b.at(2.0) == Approx(30.0));  // halfway from 10 to 50
  CHECK(b.at(2.5) == Approx(40.0));
  CHECK(b.at(3.5) == 50.0);
  CHECK(b.at(9.0) == 50.0);
  CHECK(Breakpoints{}.at(1.0) == 0.0);
}

TEST_CASE("a set-point file names fingers - its text round-trips", "[setpoints]") {
  const auto p = parse_setpoints("# the seed ramp\ntime_s, index, middle\n0,0,5\n2.5,0,5\n3.5,100,60 # end\n");
  REQUIRE(p.fingers[1]);
  REQUIRE(p.fingers[2]);
  CHECK_FALSE(p.fingers[0]);
  CHECK(p.fingers[1]->points.size() == 3);
  CHECK(p.fingers[2]->at(3.0) == Approx(32.5));
  const Breakpoints ref{{{0.0, 0.0}, {2.5, 0.0}, {3.5, 100.0}, {13.4, 100.0}, {14.4, 0.1 + 0.2}}};
  const auto back = parse_setpoints(to_setpoints_csv(ref, {1, 4}));
  REQUIRE(back.fingers[4]);
  CHECK(back.fingers[1]->points == ref.points);  // exact: full double precision
  CHECK(back.fingers[4]->points == ref.points);
}

TEST_CASE("bad set-point files say where and what is allowed", "[setpoints]") {
  CHECK_THAT(error_of("t,index\n0,1\n"), Catch::Contains("sp.csv:1") && Catch::Contains("header"));
  CHECK_THAT(error_of("time_s,pinky\n0,1\n"),
             Catch::Contains("unknown finger 'pinky'") && Catch::Contains("allowed: thumb"));
  CHECK_THAT(error_of("time_s,index,index\n0,1,1\n"), Catch::Contains("named twice"));
  CHECK_THAT(error_of("time_s,index\n0,1\n1\n"), Catch::Contains("sp.csv:3") && Catch::Contains("1 values"));
  CHECK_THAT(error_of("time_s,index\n1,1\n1,2\n"), Catch::Contains("strictly increase"));
  CHECK_THAT(error_of("time_s,index\n0,nan\n"),
             Catch::Contains("column 2 (index)") && Catch::Contains("not a finite angle"));
  CHECK_THAT(error_of("time_s,index\n-1,3\n"), Catch::Contains("time >= 0"));
  CHECK_THAT(error_of("time_s,index\n"), Catch::Contains("no breakpoint rows"));
  CHECK_THROWS_AS(load_setpoints("/nonexistent/sp.csv"), FileError);
}

TEST_CASE("the generator replays set points for the fingers they name", "[setpoints]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  GeneratorConfig cfg = make_generator_config(lib);
  const auto sp = parse_setpoints("time_s,index\n0,0\n2.5,0\n3.5,100\n");
  TrajectoryGenerator gen(lib, cfg, {}, sp);
  TickOutput out;
  (void)gen.tick(300, out);  // t = 3.0 s: inside the ramp
  REQUIRE(out.n == cfg.window);
  for (int i = 0; i < out.n; ++i) {
    const double t = (300 + i) * cfg.ts;
    CHECK(out.w[1][i] == sp.fingers[1]->at(t));  // the same function, bit for bit
  }
  CHECK(out.w[1][0] == Approx(50.0));
  CHECK(out.flags[1].has(WindowFlag::kMoving));
  CHECK(out.flags[2].has(WindowFlag::kHolding));  // middle: the planner's rest
  // Outside the joint limits: refused at construction, naming the finger.
  const auto bad = parse_setpoints("time_s,thumb\n0,0\n1,120\n");
  try {
    TrajectoryGenerator g2(lib, cfg, {}, bad);
    FAIL("no error for 120 deg on the thumb");
  } catch (const ConfigError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("thumb") && Catch::Contains("joint limits"));
  }
}
