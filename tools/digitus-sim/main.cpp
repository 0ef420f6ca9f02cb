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
  bool constrained = false, gateway_limits = false, quantization_aware = false;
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

// One colour per controller in every figure (gnuplot's default cycles by series index, so a
// controller's colour changed with the set of series); the set point is black, drawn last.
std::string controller_color(const std::string& c) {
  if (c == "pid") return "#d62728";
  if (c == "pi") return "#ff7f0e";
  if (c == "gpc") return "#1f77b4";
  if (c == "gpc_preview") return "#2ca02c";
  return "#7f7f7f";
}

plot::Series setpoint_series(const sim::RunResult& r) {
  plot::Series s{"set point", r.t, r.w, "lines"};
  s.color = "#000000";
  s.dash = true;
  return s;
}

void write_plots(const std::string& dir, const sim::Scenario& sc, const std::string& case_label,
                 const std::vector<sim::RunResult>& runs, const std::string& beside_label,
                 const std::vector<sim::RunResult>& beside) {
  std::vector<plot::Series> pos, duty;
  for (const auto& r : runs) {
    pos.push_back({r.controller, r.t, r.y, "steps", controller_color(r.controller)});
    duty.push_back({r.controller, r.t, r.u, "steps", controller_color(r.controller)});
  }
  pos.push_back(setpoint_series(runs.front()));  // on top of the traces
  const std::string base = dir + "/" + sc.name;
  const std::string what = sc.name + " (" + case_label + ")";
  plot::render_png(base + "-position.png",
                   {{"Finger position, " + what + " (paper fig. 6)", "t [s]", "position [deg]",
                     pos}});
  plot::render_png(base + "-control.png",
                   {{"Control action, " + what + " (paper fig. 7)", "t [s]", "duty [%]", duty}});
  plot::Panel zoom{"Rise 2-4 s, " + what + " (paper fig. 8)", "t [s]", "position [deg]", pos,
                   2.0, 4.0};
  plot::render_png(base + "-rise.png", {zoom});
  if (sc.steady_hold.t1 > sc.steady_hold.t0) {  // where a limit cycle at hold shows
    plot::Panel hold{"Control action at the settled hold, " + what, "t [s]", "duty [%]", duty,
                     sc.steady_hold.t0, sc.steady_hold.t1};
    plot::render_png(base + "-hold.png", {hold});
  }
  // Energy per phase: one bar per controller and phase, both cases, log scale (the PID's
  // chatter and the GPC differ by orders of magnitude).
  auto bars = [&](const std::string& label, const std::vector<sim::RunResult>& rs) {
    plot::Panel p{"Energy per phase, " + sc.name + " (" + label + ")", "phase", "energy [J]",
                  {}};
    p.logy = true;
    p.boxes = true;
    const double width = 0.8 / static_cast<double>(rs.size());
    p.box_width = width;
    for (std::size_t i = 0; i < sc.phases.size(); ++i)
      p.xtics.emplace_back(static_cast<double>(i), sc.phases[i].name);
    for (std::size_t c = 0; c < rs.size(); ++c) {
      plot::Series s{rs[c].controller, {}, {}, "boxes", controller_color(rs[c].controller)};
      for (std::size_t i = 0; i < rs[c].phases.size(); ++i) {
        s.x.push_back(static_cast<double>(i) - 0.4 + width * (static_cast<double>(c) + 0.5));
        s.y.push_back(std::max(rs[c].phases[i].energy_j, 1e-6));  // log scale: floor 1 uJ
      }
      p.series.push_back(s);
    }
    return p;
  };
  std::vector<plot::Panel> energy = {bars(case_label, runs)};
  if (!beside.empty()) energy.push_back(bars(beside_label, beside));
  plot::render_png(base + "-energy.png", energy);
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

const sim::RunResult* find_run(const std::vector<sim::RunResult>& runs, const std::string& c) {
  for (const auto& r : runs)
    if (r.controller == c) return &r;
  return nullptr;
}

// a / b, or NaN when b is 0 (printed "n/a", JSON null).
double ratio(double a, double b) { return b != 0.0 ? a / b : std::nan(""); }

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json phases_json(const sim::RunResult& r) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& p : r.phases) j[p.name] = sim::to_json(p);
  return j;
}

// gpc_preview / pid per phase and for the whole run, in both cases (needs both controllers).
nlohmann::json ratios_json(const std::vector<sim::RunResult>& runs,
                           const std::vector<sim::RunResult>& beside, const std::string& name,
                           const std::string& beside_name) {
  nlohmann::json j = nlohmann::json::object();
  auto one = [](const std::vector<sim::RunResult>& rs) -> nlohmann::json {
    const auto *g = find_run(rs, "gpc_preview"), *p = find_run(rs, "pid");
    if (!g || !p) return nullptr;
    nlohmann::json o;
    for (std::size_t i = 0; i < g->phases.size(); ++i)
      o[g->phases[i].name] = {
          {"iae", number_or_null(ratio(g->phases[i].iae, p->phases[i].iae))},
          {"energy_j", number_or_null(ratio(g->phases[i].energy_j, p->phases[i].energy_j))}};
    o["total"] = {{"iae", number_or_null(ratio(g->metrics.iae, p->metrics.iae))},
                  {"energy_j", number_or_null(ratio(g->energy_j, p->energy_j))}};
    return o;
  };
  j["gpc_preview/pid"][name] = one(runs);
  j["gpc_preview/pid"][beside_name] = one(beside);
  return j;
}

// Per phase, the two cases side by side: IAE, energy, mean |du| and the amplitude of u about
// its mean; after each phase the ratios gpc_preview / pid.
void print_phase_table(const std::vector<sim::RunResult>& runs, const std::string& label,
                       const std::vector<sim::RunResult>& beside, const std::string& beside_label,
                       std::ostream& os) {
  if (runs.empty() || runs.front().phases.empty()) return;
  char line[320];
  std::snprintf(line, sizeof line, "per phase: %-36s | %s\n", label.c_str(),
                beside_label.c_str());
  os << line;
  std::snprintf(line, sizeof line,
                "%-10s %-16s %8s %10s %8s %8s | %8s %10s %8s %8s\n", "phase", "controller", "IAE",
                "energy_J", "mean|du|", "max|u-m|", "IAE", "energy_J", "mean|du|", "max|u-m|");
  os << line;
  auto fmt_ratio = [](double v) {
    char b[32];
    if (std::isfinite(v)) {
      std::snprintf(b, sizeof b, "%.3g", v);
    } else {
      std::snprintf(b, sizeof b, "n/a");
    }
    return std::string(b);
  };
  const auto *gp = find_run(runs, "gpc_preview"), *pp = find_run(runs, "pid");
  const auto *gb = find_run(beside, "gpc_preview"), *pb = find_run(beside, "pid");
  const std::size_t nph = runs.front().phases.size();
  for (std::size_t i = 0; i <= nph; ++i) {
    const bool total = i == nph;
    for (std::size_t c = 0; c < runs.size(); ++c) {
      const auto& a = runs[c];
      const auto* b = find_run(beside, a.controller);
      if (total) {
        std::snprintf(line, sizeof line, "%-10s %-16s %8.3f %10.4f %8s %8s | %8.3f %10.4f\n",
                      "total", a.controller.c_str(), a.metrics.iae, a.energy_j, "", "",
                      b ? b->metrics.iae : NAN, b ? b->energy_j : NAN);
      } else {
        const auto& pa = a.phases[i];
        const sim::PhaseMetrics pb_ = b ? b->phases[i] : sim::PhaseMetrics{};
        std::snprintf(line, sizeof line,
                      "%-10s %-16s %8.3f %10.4f %8.3f %8.3f | %8.3f %10.4f %8.3f %8.3f\n",
                      pa.name.c_str(), a.controller.c_str(), pa.iae, pa.energy_j, pa.mean_abs_du,
                      pa.u_max_dev, pb_.iae, pb_.energy_j, pb_.mean_abs_du, pb_.u_max_dev);
      }
      os << line;
    }
    if (gp && pp) {
      const double ri = total ? ratio(gp->metrics.iae, pp->metrics.iae)
                              : ratio(gp->phases[i].iae, pp->phases[i].iae);
      const double re = total ? ratio(gp->energy_j, pp->energy_j)
                              : ratio(gp->phases[i].energy_j, pp->phases[i].energy_j);
      double bi = NAN, be = NAN;
      if (gb && pb) {
        bi = total ? ratio(gb->metrics.iae, pb->metrics.iae)
                   : ratio(gb->phases[i].iae, pb->phases[i].iae);
        be = total ? ratio(gb->energy_j, pb->energy_j)
                   : ratio(gb->phases[i].energy_j, pb->phases[i].energy_j);
      }
      std::snprintf(line, sizeof line, "%-10s %-16s %8s %10s %8s %8s | %8s %10s\n", "",
                    "gpc_preview/pid", fmt_ratio(ri).c_str(), fmt_ratio(re).c_str(), "", "",
                    fmt_ratio(bi).c_str(), fmt_ratio(be).c_str());
      os << line;
    }
  }
  const auto& sh = runs.front().steady_hold;
  if (sh.ticks == 0) return;
  std::snprintf(line, sizeof line, "steady hold %.2f-%.2f s (a limit cycle shows here):\n",
                sh.t0, sh.t1);
  os << line;
  for (const auto& a : runs) {
    const auto* b = find_run(beside, a.controller);
    const sim::PhaseMetrics x = b ? b->steady_hold : sim::PhaseMetrics{};
    std::snprintf(line, sizeof line,
                  "%-10s %-16s %8.3f %10.6f %8.4f %8.4f | %8.3f %10.6f %8.4f %8.4f\n", "steady",
                  a.controller.c_str(), a.steady_hold.iae, a.steady_hold.energy_j,
                  a.steady_hold.mean_abs_du, a.steady_hold.u_max_dev, x.iae, x.energy_j,
                  x.mean_abs_du, x.u_max_dev);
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
  // Two cases, both printed: the paper's protocol (the duty goes straight to the plant) and
  // the stack's actuator (the gateway's clamp, rate limit and joint guard between controller
  // and plant, the applied duty fed back). The primary case (the whole-run table, the CSV,
  // the position and duty figures, `runs` in the JSON) is the paper's unless --gateway-limits.
  auto run_case = [&](bool gateway) {
    controller::ControllerConfig cfg;
    if (!o.tfilter.empty()) cfg.t_filter = o.tfilter;
    cfg.gpc.constrained = o.constrained;
    if (o.quantization_aware) cfg.gpc.quantization = 360.0 / fp.counts_per_turn;
    sim::RunOptions ro;
    ro.window = o.window;
    ro.seed = o.seed;
    if (gateway) {  // the gateway's defaults (docs/gateway.md), this finger's range
      controller::DutyLimits l;
      l.min_deg = fp.min_deg;
      l.max_deg = fp.max_deg;
      ro.gateway_limits = l;
    } else {
      // No joint guard: the PID's anti-windup is told where the encoder sees the end stops
      // (behind the gateway the guard's zero duty is fed back instead, as in the stack).
      cfg.stop_min_deg = sim::encoder_reading(fp, fp.min_deg);
      cfg.stop_max_deg = sim::encoder_reading(fp, fp.max_deg);
    }
    std::vector<sim::RunResult> runs;
    for (const auto& c : o.controllers) {
      runs.push_back(sim::run_closed_loop(sc, controller::parse_controller_kind(c), design_model,
                                          cfg, fp, ro));
    }
    return runs;
  };
  const std::string paper_label = "paper protocol", gateway_label = "gateway limits";
  const std::vector<sim::RunResult> runs = run_case(o.gateway_limits);
  const std::vector<sim::RunResult> beside = run_case(!o.gateway_limits);
  const std::string& label = o.gateway_limits ? gateway_label : paper_label;
  const std::string& beside_label = o.gateway_limits ? paper_label : gateway_label;
  std::cout << "scenario " << sc.name << " (" << sc.description << "), finger " << o.finger
            << ", Ts " << sc.ts << " s, model " << model.source.value("method", "file") << ", "
            << label << (o.quantization_aware ? ", GPC quantization-aware estimate" : "")
            << "\n";
  print_table(runs, std::cout);
  // A result that is not finite is an error, named, never a table row with exit 0.
  for (const auto* set : {&runs, &beside}) {
    for (const auto& r : *set) {
      const auto& m = r.metrics;
      for (const auto& [name, v] : {std::pair<const char*, double>{"IAE", m.iae}, {"ISE", m.ise},
                                    {"RMSE", m.rmse}, {"max|e|", m.max_abs_error},
                                    {"energy_J", m.energy_j}, {"effort_u2", m.effort_u2}})
        if (!std::isfinite(v))
          throw RunTimeError("the " + r.controller + " run diverged: " + name + " is " +
                             std::to_string(v) + " (scenario " + sc.name + ", " +
                             (set == &runs ? label : beside_label) + ")");
    }
  }
  print_phase_table(runs, label, beside, beside_label, std::cout);

  nlohmann::json j;
  j["scenario"] = sc.name;
  j["description"] = sc.description;
  j["ts"] = sc.ts;
  j["finger"] = o.finger;
  j["case"] = o.gateway_limits ? "gateway_limits" : "paper";
  j["gpc_quantization_aware"] = o.quantization_aware;
  j["model"] = controller::to_json(design_model);
  for (const auto& r : runs) {
    nlohmann::json rj = controller::to_json(r.metrics);
    const nlohmann::json tj = controller::to_json(r.metrics_true);
    rj["true_position"] = {{"iae", tj["iae"]},
                           {"rmse", tj["rmse"]},
                           {"max_abs_error", tj["max_abs_error"]},
                           {"overshoot", tj["overshoot"]}};
    rj["design"] = r.design;
    rj["phases"] = phases_json(r);
    if (r.steady_hold.ticks > 0) rj["steady_hold"] = sim::to_json(r.steady_hold);
    j["runs"][r.controller] = rj;
  }
  j["beside"]["case"] = o.gateway_limits ? "paper" : "gateway_limits";
  for (const auto& r : beside) {
    nlohmann::json rj = controller::to_json(r.metrics);
    rj["design"] = r.design;
    rj["phases"] = phases_json(r);
    if (r.steady_hold.ticks > 0) rj["steady_hold"] = sim::to_json(r.steady_hold);
    j["beside"]["runs"][r.controller] = rj;
  }
  j["ratios"] = ratios_json(runs, beside, j["case"], j["beside"]["case"]);
  if (!o.json_path.empty()) write_json(o.json_path, j);
  if (!o.csv_dir.empty()) {
    std::filesystem::create_directories(o.csv_dir);
    const std::string path = o.csv_dir + "/" + sc.name + ".csv";
    write_csv(path, runs);
    std::cout << "wrote " << path << "\n";
  }
  if (!o.plot_dir.empty()) {
    std::filesystem::create_directories(o.plot_dir);
    const std::string qa = o.quantization_aware ? ", GPC quantization-aware" : "";
    write_plots(o.plot_dir, sc, label + qa, runs, beside_label + qa, beside);
    std::cout << "wrote " << o.plot_dir << "/" << sc.name
              << "-{position,control,rise,hold,energy}.png\n";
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
               "controller and plant, as in the distributed stack, as the primary case (the "
               "whole-run table, CSV, figures, JSON runs); the per-phase table always shows "
               "both cases");
  app.add_flag("--quantization-aware", o.quantization_aware,
               "GPC designs use a quantization-aware output estimate: their one-step prediction "
               "projected onto the encoder count's cell (removes the hold-phase limit cycle; "
               "docs/architecture.md, \"GPC\")");
  app.add_option("--tfilter", o.tfilter,
                 "T filter polynomial of the GPC designs (default 1,-1.6,0.64 = (1-0.8z^-1)^2; "
                 "1 = the paper's C = 1)")
      ->delimiter(',');
  app.add_option("--seed", o.seed, "plant noise seed")->capture_default_str();
  app.add_option("--json", o.json_path, "write the metrics as JSON");
  app.add_option("--csv", o.csv_dir, "write <scenario>.csv (t, w, y and u per controller) here");
  app.add_option("--plot", o.plot_dir,
                 "write PNG figures here (paper figs. 6, 7, 8 and the energy per phase)");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-sim"); rc >= 0) return rc;
  flush_subnormals_to_zero();  // as the nodes do (digitus/common/fp.hpp)
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "digitus-sim: error: " << e.what() << "\n";
    return digitus::exit_code_of(e);
  }
}
