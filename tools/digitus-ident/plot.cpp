#include "plot.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "digitus/common/error.hpp"

namespace digitus::tools {
namespace {

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw FileError("cannot write " + path);
  out << text;
  if (!out) throw FileError("error while writing " + path);
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

void run_gnuplot(const std::string& script) {
  const std::string cmd = "gnuplot " + quote(script);
  if (std::system(cmd.c_str()) != 0) {
    throw FileError("gnuplot failed on " + script + " (run it by hand to see why)");
  }
}

}  // namespace

void plot_report(const ident::Report& r, const std::string& dir) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    throw FileError("--plot needs gnuplot on the PATH (Debian: apt-get install gnuplot-nox)");
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw FileError("cannot create plot directory " + dir + ": " + ec.message());
  const bool pos = r.options.integrating;
  // Validation: column 1 time, 2 measured, then one column per method.
  {
    std::ofstream d(dir + "/validation.dat");
    if (!d) throw FileError("cannot write " + dir + "/validation.dat");
    const Eigen::VectorXd& y = pos ? r.y_val_position : r.y_val;
    for (Eigen::Index k = 0; k < y.size(); ++k) {
      d << r.ts * static_cast<double>(k) << " " << y[k];
      for (const auto& m : r.models) d << " " << (pos ? m.sim_val_position[k] : m.sim_val[k]);
      d << "\n";
    }
  }
  std::string gp = "set terminal pngcairo size 1200,600\nset output " +
                   quote(dir + "/validation.png") + "\nset title 'validation: measured vs simulated " +
                   (pos ? std::string("position") : std::string("output")) +
                   "'\nset xlabel 't [s]'\nset ylabel " + quote(r.options.output_unit) +
                   "\nset key outside right\nplot " + quote(dir + "/validation.dat") +
                   " using 1:2 with lines lw 2 lc 'gray' title 'measured'";
  for (std::size_t k = 0; k < r.models.size(); ++k) {
    const auto& m = r.models[k];
    char fit[64];
    std::snprintf(fit, sizeof fit, " (%.1f%%)", pos ? m.fit_val_position : m.fit_val);
    gp += ", '' using 1:" + std::to_string(k + 3) + " with lines title " + quote(m.method + fit);
  }
  write_file(dir + "/validation.gp", gp + "\n");
  run_gnuplot(dir + "/validation.gp");

  {
    std::ofstream d(dir + "/residuals.dat");
    if (!d) throw FileError("cannot write " + dir + "/residuals.dat");
    const int lags = r.models.empty() ? 0 : r.models[0].residuals.max_lag;
    for (int k = 0; k <= lags; ++k) {
      d << k;
      for (const auto& m : r.models) d << " " << m.residuals.autocorr[k];
      d << "\n";
    }
  }
  const double bound = r.models.empty() ? 0.0 : r.models[0].residuals.bound;
  std::string gr = "set terminal pngcairo size 1000,500\nset output " +
                   quote(dir + "/residuals.png") +
                   "\nset title 'residual autocorrelation (validation, one-step errors), 99% "
                   "bound'\nset xlabel 'lag [samples]'\nset key outside right\nplot " +
                   std::to_string(bound) + " with lines dt 2 lc 'black' title 'bound', " +
                   std::to_string(-bound) + " with lines dt 2 lc 'black' notitle";
  for (std::size_t k = 0; k < r.models.size(); ++k) {
    gr += ", " + quote(dir + "/residuals.dat") + " using 1:" + std::to_string(k + 2) +
          " with linespoints title " + quote(r.models[k].method);
  }
  write_file(dir + "/residuals.gp", gr + "\n");
  run_gnuplot(dir + "/residuals.gp");
}

}  // namespace digitus::tools
