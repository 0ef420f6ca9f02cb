// Times one control tick of the simulated plant: Finger::step and Hand::step over Ts = 10 ms
// (100 substeps at the default 0.1 ms) under a seeded random duty. Prints JSON; asserts nothing.
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>

#include <digitus/bench/harness.hpp>

#include "digitus/plant_sim/hand.hpp"

using namespace digitus::plant_sim;

int main() {
  constexpr double kTs = 0.01;
  NoiseSource rng(42);
  std::array<double, 64> duties{};
  for (auto& d : duties) {
    d = 30.0 * rng.gaussian();
  }

  Finger finger(default_hand_params().fingers[1], Posture::kPalmUp, 1);
  finger.reset(40.0);
  std::size_t k = 0;
  const auto finger_ns = digitus::bench::time_per_call_ns(
      [&] {
        auto s = finger.step(duties[k++ % duties.size()], kTs);
        digitus::bench::do_not_optimize(s);
        if (finger.true_deg() > 100.0 || finger.true_deg() < 10.0) {
          finger.reset(40.0);
        }
      },
      2000, 10);

  Hand hand;
  hand.reset({40, 40, 40, 40, 40, 40});
  std::array<double, kNumFingers> duty{};
  const auto hand_ns = digitus::bench::time_per_call_ns(
      [&] {
        for (std::size_t i = 0; i < kNumFingers; ++i) {
          duty[i] = duties[(k + i) % duties.size()];
        }
        ++k;
        auto s = hand.step(duty, kTs);
        digitus::bench::do_not_optimize(s);
        if (hand.finger(1).true_deg() > 100.0 || hand.finger(1).true_deg() < 10.0) {
          hand.reset({40, 40, 40, 40, 40, 40});
        }
      },
      500, 10);

  nlohmann::json out;
  out["ts_s"] = kTs;
  out["substeps_per_tick"] = std::lround(kTs / finger.params().step_s);
  out["finger_step_ns"] = digitus::bench::to_json(digitus::bench::summarize(finger_ns));
  out["hand_step_ns"] = digitus::bench::to_json(digitus::bench::summarize(hand_ns));
  std::cout << out.dump(2) << "\n";
  return 0;
}
