// digitus-ident: identification of a SISO plant (a finger) from logged experiments; prints the
// paper's Table-1 analogue, writes REPORT.json and the CARIMA model file the GPC loads.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/ident/identify.hpp"
#include "plot.hpp"

namespace {

std::vector<std::string> parse_methods(const std::string& s) {
  if (s == "all") return {"arx", "oe", "pem", "bj", "n4sid"};
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string m;
  while (std::getline(in, m, ',')) out.push_back(m == "all" ? "arx" : m);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "digitus-ident: ARX (with order search), IV, OE, PEM (ARMAX), Box-Jenkins and N4SID from\n"
      "t,u,y logs.\n"
      "Delay convention (MATLAB's arx): nk samples pass before b0 acts, y(t) = ... + b0 u(t-nk);\n"
      "the paper's finger is --na 2 --nb 2 --nk 1. GNU Octave's arx counts the delay differently:\n"
      "check a model from Octave against a known system before comparing (docs/identification.md)."};
  std::string data, validation, method = "all", json_path, model_path, plot_dir;
  std::string tcol = "t", ucol = "u", ycol = "y", criterion = "mdl", select = "best";
  double split_fraction = 2.0 / 3.0;
  digitus::ident::Options opt;
  app.add_option("--data", data, "identification CSV (header t,u,y or --*-col names)")
      ->required();
  app.add_option("--validation", validation,
                 "validation CSV; without it --data is split (see --split)");
  app.add_option("--split", split_fraction,
                 "fraction of --data used for identification when --validation is absent")
      ->check(CLI::Range(0.05, 0.95));
  app.add_option("--method", method,
                 "arx|iv|oe|pem|bj|n4sid|all, or a comma list (default all = arx,oe,pem,bj,n4sid)");
  app.add_option("--na", opt.structure.na, "poles: A has na+1 coefficients")->check(CLI::Range(0, 50));
  app.add_option("--nb", opt.structure.nb, "B coefficients")->check(CLI::Range(1, 50));
  app.add_option("--nk", opt.structure.nk, "samples before b0 acts (MATLAB)")->check(CLI::Range(1, 200));
  app.add_flag("--search", opt.search, "ARX order search (arxstruc/selstruc) over the ranges below");
  app.add_option("--na-max", opt.range.na_max, "order search: na in 1..na-max")->check(CLI::Range(1, 20));
  app.add_option("--nb-max", opt.range.nb_max, "order search: nb in 1..nb-max")->check(CLI::Range(1, 20));
  app.add_option("--nk-max", opt.range.nk_max, "order search: nk in 1..nk-max")->check(CLI::Range(1, 50));
  app.add_option("--criterion", criterion, "order search criterion: mdl|aic|val");
  app.add_flag("--integrating", opt.integrating,
               "type-1 plant: identify on output increments, report position fits too");
  bool no_detrend = false;
  app.add_flag("--no-detrend", no_detrend, "keep the means of u and y");
  app.add_option("--lowpass", opt.lowpass_hz, "zero-phase low-pass of u and y, Hz (0 = off)");
  app.add_option("--nc", opt.nc, "PEM: order of the ARMAX C polynomial")->check(CLI::Range(0, 20));
  app.add_option("--nd", opt.nd, "BJ: order of the noise denominator D (--nc: of C)")
      ->check(CLI::Range(0, 20));
  std::string n4sid_order;
  app.add_option("--n4sid-order", n4sid_order,
                 "N4SID state dimension N, or 'auto' (largest gap of the log canonical "
                 "correlations); default: na when --na or --search is given, else auto");
  std::string weighting = "moesp";
  app.add_option("--weighting", weighting,
                 "N4SID weighting of the oblique projection: moesp (default), n4sid or cva")
      ->check(CLI::IsMember({"moesp", "n4sid", "cva"}));
  app.add_option("--horizon", opt.n4sid_horizon,
                 "N4SID block rows (> order); 0 = automatic (least simulation error on the "
                 "identification data over order+1..order+10)")
      ->check(CLI::Range(0, 500));
  app.add_flag("--feedthrough", opt.n4sid_feedthrough,
               "N4SID estimates D (MATLAB's nk = 0): its model's nk is --nk minus 1");
  std::string x0 = "zero";
  app.add_option("--x0", x0,
                 "zero (default) or estimate: also report the fits from the initial state that "
                 "fits best (as MATLAB's compare)")
      ->check(CLI::IsMember({"zero", "estimate"}));
  app.add_option("--select", select, "model written to --model: best (validation fit) or a method");
  app.add_option("--time-col", tcol, "name of the time column");
  app.add_option("--input-col", ucol, "name of the input column");
  app.add_option("--output-col", ycol, "name of the output column");
  app.add_option("--input-unit", opt.input_unit, "unit of u written to the model file");
  app.add_option("--output-unit", opt.output_unit, "unit of y written to the model file");
  app.add_option("--json", json_path, "write the report {\"models\": [...]} here");
  app.add_option("--model", model_path, "write the selected CARIMA model file here");
  app.add_option("--plot", plot_dir, "write validation.png and residuals.png here (gnuplot)");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-ident"); rc >= 0) return rc;

  try {
    opt.methods = parse_methods(method);
    opt.n4sid_weighting = digitus::ident::weighting_from_string(weighting);
    opt.x0_estimate = x0 == "estimate";
    if (n4sid_order == "auto") {
      opt.n4sid_order = -1;
    } else if (!n4sid_order.empty()) {
      std::size_t used = 0;
      int v = -2;
      try {
        v = std::stoi(n4sid_order, &used);
      } catch (const std::exception&) {
      }
      if (used != n4sid_order.size() || v < 1 || v > 20) {
        throw digitus::ConfigError("--n4sid-order must be 1..20 or auto, got '" + n4sid_order +
                                   "'");
      }
      opt.n4sid_order = v;
    } else {
      // Not given: the order of the other methods when the user chose one, else the singular
      // values decide (issue 12).
      opt.n4sid_order = (app.count("--na") > 0 || opt.search) ? 0 : -1;
    }
    opt.detrend = !no_detrend;
    opt.select = select;
    opt.criterion = digitus::ident::criterion_from_string(criterion);
    const digitus::ident::CsvColumns cols{tcol, ucol, ycol};
    digitus::ident::Dataset id = digitus::ident::read_csv(data, cols);
    digitus::ident::Dataset val;
    if (validation.empty()) {
      std::tie(id, val) = digitus::ident::split(id, split_fraction);
    } else {
      val = digitus::ident::read_csv(validation, cols);
    }
    const digitus::ident::Report rep = digitus::ident::identify_all(id, val, opt);
    if (rep.has_search) {
      const auto& b = rep.search.best;
      std::cout << "order search (" << criterion << "): na=" << b.na << " nb=" << b.nb
                << " nk=" << b.nk << "\n";
    }
    std::cout << digitus::ident::table(rep);
    for (const auto& m : rep.models) {
      for (const auto& w : m.estimate.warnings) std::cerr << "warning: " << w << "\n";
    }
    // A result that is not finite is an error naming what diverged (e.g. N4SID on an input
    // that does not excite the plant), never a table with exit 0.
    std::string diverged;
    for (const auto& m : rep.models) {
      for (const auto& [name, v] :
           {std::pair<const char*, double>{"fit_id", m.fit_id}, {"fit_val", m.fit_val},
            {"fit_val_one_step", m.fit_val_one_step}, {"dc_gain", m.dc_gain},
            {"fit_val_x0", opt.x0_estimate ? m.fit_val_x0 : 0.0}})
        if (!std::isfinite(v))
          diverged += (diverged.empty() ? "" : "; ") + m.method + " " + name + " = " +
                      std::to_string(v);
    }
    if (!diverged.empty())
      throw digitus::RunTimeError("identification gave non-finite results (" + diverged +
                                  "); is the input exciting the plant (a PRBS, not a constant)?");
    if (!json_path.empty()) {
      std::ofstream out(json_path);
      if (!out) throw digitus::FileError("cannot write report " + json_path);
      out << digitus::ident::to_json(rep).dump(2) << "\n";
    }
    if (!model_path.empty()) {
      digitus::controller::save_model(rep.model(), model_path);
      std::cout << "model (" << rep.models[rep.selected].method << ") written to " << model_path
                << "\n";
    }
    if (!plot_dir.empty()) digitus::tools::plot_report(rep, plot_dir);
  } catch (const std::exception& e) {
    std::cerr << "digitus-ident: error: " << e.what() << "\n";
    return digitus::exit_code_of(e);
  }
  return 0;
}
