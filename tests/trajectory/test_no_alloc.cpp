// The per-cycle path (window, align, request, scripted advance, generator tick) allocates
// nothing.
// Counts every allocation with tests/support/alloc_counter (off under AddressSanitizer).
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "alloc_counter.hpp"

#include "digitus/trajectory/generator.hpp"
#include "digitus/trajectory/planner.hpp"
#include "digitus/trajectory/script.hpp"
#include "digitus/trajectory/window_align.hpp"


using namespace digitus::trajectory;

TEST_CASE("10,000 ticks of windows, alignment and requests allocate nothing", "[alloc]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner planner(lib, planner_config_for(lib));
  ScriptedIntent script(
      parse_script("0.5,power\n2.0,open\n3.1,pinch\n3.5,point\n5,rest\n", ScriptFormat::kCsv, lib),
      0.2);
  FingerArray measured{};
  double w[21], aligned[21];
  double acc = 0.0;
  const long before = digitus::testing::allocations();
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 0.01;
    (void)script.advance(t, planner, measured);
    if (k % 700 == 0) {
      (void)planner.request(k % 1400 == 0 ? "hook" : "tripod", t, measured);
    }
    for (std::size_t f = 0; f < kFingerCount; ++f) {
      const WindowFlags fl = planner.window(f, k, 0.01, 21, w);
      acc += fl.ok() ? w[0] : 0.0;
      measured[f] = w[0];
      const AlignStatus st = align_window(w, 21, k, k + 2, aligned, 21, 3);
      acc += st.ok() ? aligned[20] : 0.0;
    }
  }
  if (digitus::testing::allocation_counting_available()) {
    CHECK(digitus::testing::allocations() - before == 0);
  } else {
    WARN("allocation counting is off under AddressSanitizer");
  }
  CHECK(std::isfinite(acc));
}

TEST_CASE("10,000 generator ticks allocate nothing", "[alloc]") {
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryGenerator gen(lib, make_generator_config(lib),
                          parse_script("0.5,power\n2.0,open\n", ScriptFormat::kCsv, lib));
  TickOutput out;
  double acc = 0.0;
  const long before = digitus::testing::allocations();
  for (int k = 0; k < 10000; ++k) {
    if (k % 300 == 0) gen.on_intent((k / 300) % 8, 0.9);
    for (std::size_t f = 0; f < kFingerCount; ++f) gen.on_state(f, out.w[f][0]);
    acc += gen.tick(k, out) == TickStatus::kOk ? out.w[1][0] : 0.0;
  }
  if (digitus::testing::allocation_counting_available()) {
    CHECK(digitus::testing::allocations() - before == 0);
  } else {
    WARN("allocation counting is off under AddressSanitizer");
  }
  CHECK(std::isfinite(acc));
}
