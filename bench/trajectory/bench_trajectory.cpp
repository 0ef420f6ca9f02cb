// Times the trajectory generator's per-tick work: one finger's 21-sample window, a full tick of
// the generator (six windows), a replanning request, and window alignment. Prints JSON;
// asserts nothing.
#include <array>
#include <cstdint>
#include <iostream>

#include <digitus/bench/harness.hpp>

#include "digitus/trajectory/generator.hpp"
#include "digitus/trajectory/window_align.hpp"

using namespace digitus::trajectory;

int main() {
  constexpr double kTs = 0.01;
  constexpr int kN = 21;
  const GraspLibrary lib = GraspLibrary::defaults();

  // A planner with some history: alternating grasps every 0.7 s over 60 s.
  TrajectoryPlanner planner(lib, planner_config_for(lib));
  for (int i = 0; i < 86; ++i) {
    (void)planner.request_planned(static_cast<std::size_t>(i % 8), 0.7 * i);
  }
  std::array<double, kN> w{};
  std::int64_t k = 0;
  const auto window_ns = digitus::bench::time_per_call_ns(
      [&] {
        auto fl = planner.window(1, k, kTs, kN, w.data());
        digitus::bench::do_not_optimize(fl);
        digitus::bench::do_not_optimize(w[kN - 1]);
        k = (k + 1) % 6000;
      },
      2000, 50);

  TrajectoryGenerator gen(lib, make_generator_config(lib));
  TickOutput out;
  std::int64_t tick = 0;
  const auto tick_ns = digitus::bench::time_per_call_ns(
      [&] {
        if (tick % 70 == 0) {
          gen.on_intent(static_cast<int>((tick / 70) % 8), 1.0);
        }
        auto st = gen.tick(tick++, out);
        digitus::bench::do_not_optimize(st);
        digitus::bench::do_not_optimize(out.w[1][0]);
      },
      2000, 10);

  TrajectoryPlanner p2(lib, planner_config_for(lib));
  FingerArray measured{};
  double t = 0.0;
  std::size_t g = 0;
  const auto request_ns = digitus::bench::time_per_call_ns(
      [&] {
        t += 0.3;
        g = (g + 1) % 8;
        auto st = p2.request(g, t, measured);
        digitus::bench::do_not_optimize(st);
      },
      2000, 10);

  std::array<double, kN> aligned{};
  std::int64_t age = 0;
  const auto align_ns = digitus::bench::time_per_call_ns(
      [&] {
        auto st = align_window(w.data(), kN, 0, age, aligned.data(), kN, 3);
        age = (age + 1) % 5;
        digitus::bench::do_not_optimize(st);
        digitus::bench::do_not_optimize(aligned[0]);
      },
      2000, 50);

  nlohmann::json j;
  j["ts_s"] = kTs;
  j["window_len"] = kN;
  j["window_one_finger_ns"] = digitus::bench::to_json(digitus::bench::summarize(window_ns));
  j["generator_tick_six_fingers_ns"] = digitus::bench::to_json(digitus::bench::summarize(tick_ns));
  j["request_ns"] = digitus::bench::to_json(digitus::bench::summarize(request_ns));
  j["align_window_ns"] = digitus::bench::to_json(digitus::bench::summarize(align_ns));
  std::cout << j.dump(2) << "\n";
  return 0;
}
