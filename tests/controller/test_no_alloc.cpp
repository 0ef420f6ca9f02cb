// Counts heap allocations during 10,000 controller steps; the per-cycle path must make none.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "alloc_counter.hpp"

#include "digitus/controller/gpc.hpp"
#include "digitus/controller/pid.hpp"


using namespace digitus::controller;

TEST_CASE("10,000 controller steps allocate nothing", "[alloc]") {
  CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  m.c = (Poly(2) << 1.0, -0.7).finished();
  GpcParams pc;
  pc.constrained = true;
  pc.u_min = -20;
  pc.u_max = 20;
  pc.du_max = 3;
  Gpc gpc(m), cgpc(m, pc);
  Pid pid(ziegler_nichols(ultimate_point(m), ZnRule::kPID, 0.01));
  gpc.reset(0, 0);
  cgpc.reset(0, 0);
  std::vector<double> window(21);
  double y = 0, u = 0, acc = 0;
  const long before = digitus::testing::allocations();
  for (int k = 0; k < 10000; ++k) {
    for (int i = 0; i < 21; ++i) window[i] = (k + i) % 400 < 200 ? 100.0 : 0.0;
    y = 0.9 * y + 0.01 * u;
    (void)gpc.step(y, window.data(), 21, u);
    acc += u;
    (void)cgpc.step(y, window.data(), 21, u);
    acc += u;
    (void)pid.step(window[0], y, u);
    acc += u;
  }
  const long after = digitus::testing::allocations();
  CHECK(std::isfinite(acc));
  if (!digitus::testing::allocation_counting_available()) {
    WARN("allocation counting is off under AddressSanitizer: only the steps run");
    return;
  }
  digitus::testing::allocate_once();  // the counter sees allocations, so this test can fail
  CHECK(digitus::testing::allocations() - after == 1);
  CHECK(after - before == 0);
}
