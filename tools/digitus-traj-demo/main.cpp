// Runs a grasp script through the trajectory generator offline and writes the six set points
// per tick as CSV (t, thumb, ..., thumb_abduction) and, with --png, a gnuplot figure. Also
// shows one preview window: with --window-at T, the 21-sample window at time T.
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/plot/plot.hpp"
#include "digitus/trajectory/generator.hpp"

using namespace digitus::trajectory;



int main(int argc, char** argv) {
  CLI::App app{"Offline run of the trajectory generator on a grasp script; CSV (+ PNG) out"};
  std::string grasps_path, config_path, script_path, out = "trajectory.csv", png;
  double seconds = 8.0, ts = 0.01, window_at = -1.0;
  int window = 21;
  app.add_option("--grasps", grasps_path, "grasp library YAML (default: embedded)");
  app.add_option("--config", config_path, "generator settings YAML (default: embedded)");
  app.add_option("--script", script_path, "grasp script (.csv 'time_s,grasp' or .yaml)")
      ->required();
  app.add_option("--seconds", seconds, "run length, s")->check(CLI::PositiveNumber);
  app.add_option("--ts", ts, "sample time, s")->check(CLI::PositiveNumber);
  app.add_option("--window", window, "set points per window (w(k) + future)");
  app.add_option("--window-at", window_at, "print the window of every finger at this time, s");
  app.add_option("--out", out, "CSV output");
  app.add_option("--png", png, "also plot to this PNG (gnuplot)");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-traj-demo"); rc >= 0) return rc;
  try {
    const GraspLibrary lib =
        grasps_path.empty() ? GraspLibrary::defaults() : GraspLibrary::load_file(grasps_path);
    GeneratorConfig cfg =
        config_path.empty() ? make_generator_config(lib) : load_generator_config(config_path, lib);
    if (!app.get_option("--ts")->empty() || config_path.empty()) {
      cfg.ts = ts;
    }
    if (!app.get_option("--window")->empty() || config_path.empty()) {
      cfg.window = window;
    }
    TrajectoryGenerator gen(lib, cfg, load_script(script_path, lib));
    std::ofstream csv(out);
    if (!csv) {
      throw digitus::FileError(out + ": cannot write");
    }
    csv << "t";
    for (auto n : kFingerNames) {
      csv << "," << n;
    }
    csv << "\n";
    const auto ticks = static_cast<std::int64_t>(std::llround(seconds / ts));
    const auto window_tick = static_cast<std::int64_t>(std::llround(window_at / ts));
    TickOutput o;
    std::vector<digitus::plot::Series> series(kFingerCount);
    for (std::size_t f = 0; f < kFingerCount; ++f) series[f].label = std::string(kFingerNames[f]);
    for (std::int64_t k = 0; k <= ticks; ++k) {
      (void)gen.tick(k, o);
      csv << static_cast<double>(k) * ts;
      for (std::size_t f = 0; f < kFingerCount; ++f) {
        csv << "," << o.w[f][0];
        series[f].x.push_back(static_cast<double>(k) * ts);
        series[f].y.push_back(o.w[f][0]);
      }
      csv << "\n";
      if (window_at >= 0 && k == window_tick) {
        for (std::size_t f = 0; f < kFingerCount; ++f) {
          std::cout << kFingerNames[f] << " (flags " << o.flags[f].bits << "):";
          for (int i = 0; i < o.n; ++i) {
            std::cout << " " << o.w[f][static_cast<std::size_t>(i)];
          }
          std::cout << "\n";
        }
      }
    }
    csv.close();
    std::cerr << "wrote " << out << " (" << ticks + 1 << " ticks)\n";
    if (!png.empty()) {
      digitus::plot::render_png(
          png, {{"Digitus trajectory: per-finger set points", "t [s]", "set point [deg]", series}},
          1100, 600);
      std::cerr << "wrote " << png << "\n";
    }
  } catch (const std::exception& e) {  // digitus::Error and I/O failures alike
    std::cerr << "error: " << e.what() << "\n";
    return digitus::exit_code_of(e);
  }
  return 0;
}
