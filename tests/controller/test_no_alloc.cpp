// Counts heap allocations during 10,000 controller steps; the per-cycle path must make none.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // malloc/free back the replaced new/delete
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "digitus/controller/gpc.hpp"
#include "digitus/controller/pid.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  const long before = g_allocations.load();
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
  const long after = g_allocations.load();
  CHECK(after - before == 0);
  CHECK(std::isfinite(acc));
}
