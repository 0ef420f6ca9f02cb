// Finger::step and Hand::step run every control tick: they must not allocate.
// Counts every allocation with tests/support/alloc_counter (off under AddressSanitizer).
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "alloc_counter.hpp"

#include "digitus/plant_sim/hand.hpp"


using namespace digitus::plant_sim;

TEST_CASE("step() does not allocate", "[plant][realtime]") {
  if (!digitus::testing::allocation_counting_available()) {
    WARN("SKIPPED: allocation counting is off under AddressSanitizer");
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
  const long before = digitus::testing::allocations();
  int bad = 0;
  for (int k = 0; k < 300; ++k) {
    for (std::size_t i = 0; i < kNumFingers; ++i) {
      duty[i] = (k / 20) % 2 ? -60.0 : 80.0;
    }
    bad += hand.step(duty, 0.01) != StepStatus::kOk;
    bad += finger.step(duty[0], 0.01) != StepStatus::kOk;
  }
  const long after = digitus::testing::allocations();
  CHECK(bad == 0);
  CHECK(after == before);
  // The counter works (so the check above can fail).
  auto* probe = new int(3);
  CHECK(digitus::testing::allocations() == after + 1);
  delete probe;
}
