// digitus-sim: the paper's closed-loop experiments offline, on the simulated finger.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/common/fp.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/plot/plot.hpp"
#include "digitus/sim/closed_loop.hpp"
#include "digitus/sim/identify.hpp"
#include "plot.hpp"  // identification figures, shared with digitus-ident

namespace {

using namespace digitus;

struct Options {
  std::string scenario = "seed-ramp";
  std::vector<std::string> controllers = {"pid", "pi", "gpc", "gpc_preview"};
  std::string model_path = "identified", hand_path, finger = "index";
  std::string model_out, setpoints_out;
  double ts = 0.01;
  std::string json_path, csv_dir, plot_dir;
  int window = 20;
  bool constrained = false, gateway_limits = false;
  std::vector<double> tfilter;
  std::uint64_t seed = 1;
};

void write_csv(const std::string& path, const std::vector<sim::RunResult>& runs) {
  std::ofstream out(path);
  if (!out) throw FileError("cannot write " + path);
  out.precision(17);  // full double precision: runs are compared sample for sample
  out << "t,w";
  for (const auto& r : runs) out << ",y_" << r.controller << ",u_" << r.controller;
  out << "\n";
  for (std::size_t k = 0; k < runs.front().t.size(); ++k) {
    out << runs.front().t[k] << "," << runs.front().w[k];
    for (const auto& r : runs) out << "," << r.y[k] << "," << r.u[k];
    out << "\n";
  }
  if (!out) throw FileError("error while writing " + path);
}

void write_plots(const std::string& dir, const std::string& name,
                 const std::vector<sim::RunResult>& runs) {
  std::vector<plot::Series> pos, duty;
  pos.push_back({"set point", runs.front().t, runs.front().w, "lines"});
  for (const auto& r : runs) {
    pos.push_back({r.controller, r.t, r.y, "steps"});
    duty.push_back({r.controller, r.t, r.u, "steps"});
  }
  const std::string base = dir + "/" + name;
  plot::render_png(base + "-position.png",
                   {{"Finger position (paper fig. 6)", "t [s]", "position [deg]", pos}});
  plot::render_png(base + "-control.png",
                   {{"Control action (paper fig. 7)", "t [s]", "duty [%]", duty}});
  plot::Panel zoom{"Rise, 2-4 s (paper fig. 8)", "t [s]", "position [deg]", pos, 2.0, 4.0};
  plot::render_png(base + "-rise.png", {zoom});
}

void print_table(const std::vector<sim::RunResult>& runs, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %9s %9s %8s %8s %9s %10s %9s %7s %9s\n", "controller",
                "IAE", "ISE", "RMSE", "max|e|", "energy_J", "effort_u2", "TV(du)", "lead_s",
                "overshoot");
  os << line;
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    std::snprintf(line, sizeof line,
                  "%-12s %9.3f %9.1f %8.3f %8.3f %9.3f %10.1f %9.1f %7.2f %8.2f%%\n",
                  r.controller.c_str(), m.iae, m.ise, m.rmse, m.max_abs_error, m.energy_j,
                  m.effort_u2, m.total_variation_du, m.lead_s, m.overshoot);
    os << line;
  }
}

void write_text(const std::string& path, const std::string& text) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  std::ofstream out(path);
  if (!out || !(out << text)) throw FileError("cannot write " + path);
}

void write_json(const std::string& path, const nlohmann::json& j) {
  write_text(path, j.dump(2) + "\n");
  std::cout << "wrote " << path << "\n";
}

// The paper's identification protocol on the simulated finger (sections 3.2, 4.1).
sim::IdentifyResult identify(const plant_sim::FingerParams& fp, double ts, bool verbose) {
  sim::IdentifyExperiment ex;
  ex.ts = ts;
  sim::IdentifyResult r = sim::identify_finger(fp, ex);
  if (verbose) {
    std::cout << "identification: PRBS +-20 % duty, " << ex.samples << " samples per posture; "
              << "identified on palm_perpendicular, validated on palm_up\n"
              << ident::table(r.report);
  }
  return r;
}

int run_identify(const Options& o, const plant_sim::FingerParams& fp) {
  const sim::IdentifyResult r = identify(fp, o.ts, true);
  if (!o.csv_dir.empty()) {
    std::filesystem::create_directories(o.csv_dir);
    for (const auto& [posture, log] : r.logs) {
      const std::string path = o.csv_dir + "/identify-" + posture + ".csv";
      ident::write_csv(log, path);
      std::cout << "wrote " << path << "\n";
    }
  }
  if (!o.json_path.empty()) write_json(o.json_path, ident::to_json(r.report));
  if (!o.plot_dir.empty()) {
    tools::plot_report(r.report, o.plot_dir);
    std::cout << "wrote " << o.plot_dir << "/{validation,residuals}.png\n";
  }
  if (!o.model_out.empty()) {
    controller::save_model(r.model, o.model_out);
    std::cout << "wrote " << o.model_out << "\n";
  }
  return 0;
}

int run(const Options& o) {
  const plant_sim::HandParams hand = o.hand_path.empty() ? plant_sim::default_hand_params()
                                                         : plant_sim::load_hand_params(o.hand_path);
  const std::size_t finger = digitus::finger_id(o.finger);
  const plant_sim::FingerParams fp = hand.finger(finger);
  if (o.scenario == "identify") return run_identify(o, fp);
  sim::Scenario sc = sim::make_scenario(o.scenario);
  sc.ts = o.ts;
  if (!o.setpoints_out.empty()) {
    write_text(o.setpoints_out, trajectory::to_setpoints_csv(sc.reference, {finger}));
    std::cout << "wrote " << o.setpoints_out << "\n";
  }
  // The model the controllers are designed on, never the scenario's changed plant:
  // "identified" runs the PRBS experiment on the nominal finger first (the whole pipeline),
  // "linear" takes the plant's physics linearised, anything else is a model file.
  const controller::CarimaModel model =
      o.model_path == "identified" ? identify(fp, sc.ts, true).model
      : o.model_path == "linear"
          ? sim::plant_linear_model(fp, plant_sim::Posture::kPalmPerpendicular, sc.ts)
          : controller::load_model(o.model_path);
  if (!o.model_out.empty()) controller::save_model(model, o.model_out);
  if (std::abs(model.ts - sc.ts) > 1e-12) {
    throw ConfigError("model ts " + std::to_string(model.ts) + " s differs from the scenario's " +
                      std::to_string(sc.ts) + " s");
  }
  const controller::CarimaModel& design_model = model;
  controller::ControllerConfig cfg;
  if (!o.tfilter.empty()) cfg.t_filter = o.tfilter;
  cfg.gpc.constrained = o.constrained;
  sim::RunOptions ro;
  ro.window = o.window;
  ro.seed = o.seed;
  if (o.gateway_limits) {  // the gateway's defaults (docs/gateway.md), this finger's range
    controller::DutyLimits l;
    l.min_deg = fp.min_deg;
    l.max_deg = fp.max_deg;
    ro.gateway_limits = l;
  }
  std::vector<sim::RunResult> runs;
  for (const auto& c : o.controllers) {
    runs.push_back(
        sim::run_closed_loop(sc, controller::parse_controller_kind(c), design_model, cfg, fp, ro));
  }
  std::cout << "scenario " << sc.name << " (" << sc.description << "), finger " << o.finger
            << ", Ts " << sc.ts << " s, model " << model.source.value("method", "file") << "\n";
  print_table(runs, std::cout);
  // A result that is not finite is an error, named, never a table row with exit 0.
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    for (const auto& [name, v] : {std::pair<const char*, double>{"IAE", m.iae}, {"ISE", m.ise},
                                  {"RMSE", m.rmse}, {"max|e|", m.max_abs_error},
                                  {"energy_J", m.energy_j}, {"effort_u2", m.effort_u2}})
      if (!std::isfinite(v))
        throw RunTimeError("the " + r.controller + " run diverged: " + name + " is " +
                           std::to_string(v) + " (scenario " + sc.name + ")");
  }

  nlohmann::json j;
  j["scenario"] = sc.name;
  j["description"] = sc.description;
  j["ts"] = sc.ts;
  j["finger"] = o.finger;
  j["model"] = controller::to_json(design_model);
  for (const auto& r : runs) {
    nlohmann::json rj = controller::to_json(r.metrics);
    const nlohmann::json tj = controller::to_json(r.metrics_true);
    rj["true_position"] = {{"iae", tj["iae"]},
                           {"rmse", tj["rmse"]},
                           {"max_abs_error", tj["max_abs_error"]},
                           {"overshoot", tj["overshoot"]}};
    rj["design"] = r.design;
    j["runs"][r.controller] = rj;
  }
  if (!o.json_path.empty()) write_json(o.json_path, j);
  if (!o.csv_dir.empty()) {
    std::filesystem::create_directories(o.csv_dir);
    const std::string path = o.csv_dir + "/" + sc.name + ".csv";
    write_csv(path, runs);
    std::cout << "wrote " << path << "\n";
  }
  if (!o.plot_dir.empty()) {
    std::filesystem::create_directories(o.plot_dir);
    write_plots(o.plot_dir, sc.name, runs);
    std::cout << "wrote " << o.plot_dir << "/" << sc.name << "-{position,control,rise}.png\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "digitus-sim: closed-loop finger experiments offline (the paper's seed ramp and "
      "variations) with PID, PI, GPC and GPC with preview"};
  std::string names;
  for (const auto& n : sim::scenario_names()) names += (names.empty() ? "" : ", ") + n;
  names += ", identify (the PRBS experiment and Table 1 only)";
  app.add_option("--scenario", o.scenario, "scenario: " + names)->capture_default_str();
  app.add_option("--controllers", o.controllers, "controllers to run: pid, pi, gpc, gpc_preview")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--model", o.model_path,
                 "model the controllers are designed on: identified (PRBS experiment on the "
                 "simulated finger, then identification), linear (the plant's linearised "
                 "physics) or a CARIMA model file (JSON)")
      ->capture_default_str();
  app.add_option("--model-out", o.model_out,
                 "write the design model (or, with --scenario "
                 "identify, the identified model) as a model file");
  app.add_option("--ts", o.ts,
                 "controller sample time, s (the model is designed or identified "
                 "at it; the paper's is 0.01)")
      ->capture_default_str()
      ->check(CLI::Range(1e-4, 1.0));
  app.add_option("--setpoints-out", o.setpoints_out,
                 "write the scenario's reference as a set-point file for the finger "
                 "(digitus-trajectory --setpoints replays it)");
  app.add_option("--hand", o.hand_path, "hand parameter YAML (default: embedded defaults)");
  app.add_option("--finger", o.finger, "finger of the hand to simulate")->capture_default_str();
  app.add_option("--window", o.window, "future set points given to the controller")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app.add_flag("--constrained", o.constrained, "GPC with duty limits solved as a QP");
  app.add_flag("--gateway-limits", o.gateway_limits,
               "put the gateway's duty rules (clamp, rate limit 100 %/tick, joint guard) between "
               "controller and plant, as in the distributed stack");
  app.add_option("--tfilter", o.tfilter,
                 "T filter polynomial of the GPC designs (default 1,-1.6,0.64 = (1-0.8z^-1)^2; "
                 "1 = the paper's C = 1)")
      ->delimiter(',');
  app.add_option("--seed", o.seed, "plant noise seed")->capture_default_str();
  app.add_option("--json", o.json_path, "write the metrics as JSON");
  app.add_option("--csv", o.csv_dir, "write <scenario>.csv (t, w, y and u per controller) here");
  app.add_option("--plot", o.plot_dir, "write PNG figures here (paper figs. 6, 7, 8)");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-sim"); rc >= 0) return rc;
  flush_subnormals_to_zero();  // as the nodes do (digitus/common/fp.hpp)
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "digitus-sim: error: " << e.what() << "\n";
    return digitus::exit_code_of(e);
  }
}
