// Finger::step and Hand::step run every control tick: they must not allocate. This file
// replaces the global operator new of its own test program with a counting one (not under
// AddressSanitizer, whose allocator cannot be mixed with a replacement in shared libraries).
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "digitus/plant_sim/hand.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define DIGITUS_COUNT_ALLOCATIONS 0
#else
#define DIGITUS_COUNT_ALLOCATIONS 1

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

using namespace digitus::plant_sim;

TEST_CASE("step() does not allocate", "[plant][realtime]") {
  if (!DIGITUS_COUNT_ALLOCATIONS) {
    WARN("allocation counting is off under AddressSanitizer");
    return;
  }
  auto hp = default_hand_params();
  for (auto& f : hp.fingers) {
    f.noise_deg = 0.2;
  }
  hp.posture = Posture::kPalmUp;
  Hand hand(hp, 11);
  hand.reset({20, 20, 20, 20, 20, 20});
  Finger finger(hp.fingers[1], Posture::kPalmDown, 3);
  std::array<double, kNumFingers> duty{};
  const long before = g_allocations.load();
  int bad = 0;
  for (int k = 0; k < 300; ++k) {
    for (std::size_t i = 0; i < kNumFingers; ++i) {
      duty[i] = (k / 20) % 2 ? -60.0 : 80.0;
    }
    bad += hand.step(duty, 0.01) != StepStatus::kOk;
    bad += finger.step(duty[0], 0.01) != StepStatus::kOk;
  }
  const long after = g_allocations.load();
  CHECK(bad == 0);
  CHECK(after == before);
  // The counter works (so the check above can fail).
  auto* probe = new int(3);
  CHECK(g_allocations.load() == after + 1);
  delete probe;
}
