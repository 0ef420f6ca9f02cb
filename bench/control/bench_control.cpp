// digitus-bench-control: per-step cost of the control core and the plant simulator.
// Inputs are recorded from a closed-loop seed-ramp run first and replayed while timing, so the
// timed loop holds nothing but the step under test. Figures only; no assertion.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "digitus/bench/harness.hpp"
#include "digitus/controller/gpc.hpp"
#include "digitus/controller/pid.hpp"
#include "digitus/plant_sim/finger.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/sim/closed_loop.hpp"
#include "digitus/common/exit_code.hpp"

using namespace digitus;

namespace {

struct Recording {
  std::vector<double> y;
  std::vector<std::vector<double>> windows;
};

// Closed loop of `gpc` on the plant over the seed ramp, recording the controller's inputs.
Recording record(controller::Gpc& gpc, const plant_sim::FingerParams& fp) {
  const sim::Scenario sc = sim::seed_ramp();
  plant_sim::Finger plant(fp, sc.posture);
  gpc.reset(0, 0);
  Recording rec;
  std::vector<double> w(21);
  for (int k = 0; k < sc.ticks(); ++k) {
    for (int i = 0; i < 21; ++i) w[i] = sc.reference.at((k + i) * sc.ts);
    const double y = plant.measured_deg();
    double u = 0;
    (void)gpc.step(y, w.data(), 21, u);
    rec.y.push_back(y);
    rec.windows.push_back(w);
    (void)plant.step(u, sc.ts);
  }
  return rec;
}

template <class Step>
std::vector<double> replay(const Recording& rec, int repeats, int per_batch, Step&& step) {
  std::vector<double> samples;
  const std::size_t n = rec.y.size();
  std::size_t k = 0;
  for (int r = 0; r < repeats; ++r) {
    auto s = bench::time_per_call_ns(
        [&] {
          step(rec.y[k], rec.windows[k].data());
          k = (k + 1) % n;
        },
        static_cast<int>(n) / per_batch, per_batch);
    samples.insert(samples.end(), s.begin(), s.end());
  }
  return samples;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"digitus-bench-control: GPC / constrained GPC / PID / plant step times"};
  bool json = false;
  int repeats = 20;
  app.add_flag("--json", json, "print the figures as JSON");
  app.add_option("--repeats", repeats, "replays of the 16 s seed ramp (1601 steps each)")
      ->capture_default_str();
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-bench-control"); rc >= 0) return rc;

  const plant_sim::FingerParams fp = plant_sim::default_hand_params().fingers[1];
  const controller::CarimaModel model =
      sim::plant_linear_model(fp, plant_sim::Posture::kPalmPerpendicular, 0.01);

  // Design time of the paper's GPC (N2 = 50, Nu = 10).
  std::vector<double> design_us;
  for (int i = 0; i < 200; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    controller::Gpc g(model);
    bench::do_not_optimize(g.gain()[0]);
    design_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }

  controller::Gpc gpc(model);
  const Recording rec = record(gpc, fp);
  double sink = 0;
  gpc.reset(0, 0);
  const auto gpc_ns = replay(rec, repeats, 16, [&](double y, const double* w) {
    double u = 0;
    (void)gpc.step(y, w, 21, u);
    sink += u;
  });

  // Constrained: duty within +-40 % and at most 5 %/sample, active on the ramps.
  controller::GpcParams cp;
  cp.constrained = true;
  cp.u_min = -40;
  cp.u_max = 40;
  cp.du_max = 5;
  controller::Gpc cgpc(model, cp);
  const Recording crec = record(cgpc, fp);
  cgpc.reset(0, 0);
  long active = 0, steps = 0;
  const auto cgpc_ns = replay(crec, repeats, 1, [&](double y, const double* w) {
    double u = 0;
    const auto s = cgpc.step(y, w, 21, u);
    active += s == controller::StepStatus::kConstrained;
    ++steps;
    sink += u;
  });

  controller::Pid pid(controller::ziegler_nichols(controller::ultimate_point(model),
                                                  controller::ZnRule::kPID, 0.01));
  const auto pid_ns = replay(rec, repeats, 16, [&](double y, const double* w) {
    double u = 0;
    (void)pid.step(w[0], y, u);
    sink += u;
  });

  // One plant step = one 10 ms controller period (100 internal steps of 0.1 ms).
  plant_sim::Finger plant(fp);
  int k = 0;
  const auto plant_ns = bench::time_per_call_ns(
      [&] {
        (void)plant.step(((k++ / 100) % 2) ? 30.0 : -30.0, 0.01);
        sink += plant.measured_deg();
      },
      20000, 1);

  const auto s_gpc = bench::summarize(gpc_ns), s_cgpc = bench::summarize(cgpc_ns),
             s_pid = bench::summarize(pid_ns), s_plant = bench::summarize(plant_ns),
             s_design = bench::summarize(design_us);
  nlohmann::json j;
  j["gpc_step_ns"] = bench::to_json(s_gpc);
  j["gpc_constrained_step_ns"] = bench::to_json(s_cgpc);
  j["gpc_constrained_step_ns"]["active_fraction"] =
      steps ? static_cast<double>(active) / static_cast<double>(steps) : 0.0;
  j["pid_step_ns"] = bench::to_json(s_pid);
  j["plant_step_ns"] = bench::to_json(s_plant);
  j["plant_step_ns"]["period_s"] = 0.01;
  j["gpc_design_us"] = s_design.median;
  j["gpc_design_us_p99"] = s_design.p99;
  j["notes"] = "gpc/pid: mean of 16-step batches (clock overhead amortised); constrained GPC "
               "and plant: per call. Inputs replayed from closed-loop seed-ramp runs.";
  j["sink"] = sink;
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("gpc step            median %8.1f ns  p99 %8.1f ns\n", s_gpc.median, s_gpc.p99);
    std::printf("gpc constrained     median %8.1f ns  p99 %8.1f ns  (constraints active %.0f %%)\n",
                s_cgpc.median, s_cgpc.p99,
                100.0 * j["gpc_constrained_step_ns"]["active_fraction"].get<double>());
    std::printf("pid step            median %8.1f ns  p99 %8.1f ns\n", s_pid.median, s_pid.p99);
    std::printf("plant step (10 ms)  median %8.1f ns  p99 %8.1f ns\n", s_plant.median, s_plant.p99);
    std::printf("gpc design          median %8.1f us\n", s_design.median);
  }
  return 0;
}
