#include "plot.hpp"

#include <cstdio>
#include <filesystem>

#include "digitus/common/error.hpp"
#include "digitus/plot/plot.hpp"

namespace digitus::tools {

void plot_report(const ident::Report& r, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw FileError("cannot create plot directory " + dir + ": " + ec.message());
  const bool pos = r.options.integrating;

  // Measured vs simulated validation output (positions when integrating, as the paper's fig. 5).
  const Eigen::VectorXd& y = pos ? r.y_val_position : r.y_val;
  std::vector<double> t(static_cast<std::size_t>(y.size()));
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = r.ts * static_cast<double>(k);
  plot::Panel val{std::string("validation: measured vs simulated ") + (pos ? "position" : "output"),
                  "t [s]", r.options.output_unit, {}};
  val.series.push_back({"measured", t, {y.data(), y.data() + y.size()}, "lines"});
  for (const auto& m : r.models) {
    const Eigen::VectorXd& s = pos ? m.sim_val_position : m.sim_val;
    char label[96];
    std::snprintf(label, sizeof label, "%s (%.1f%%)", m.method.c_str(),
                  pos ? m.fit_val_position : m.fit_val);
    val.series.push_back({label, t, {s.data(), s.data() + s.size()}, "lines"});
  }
  plot::render_png(dir + "/validation.png", {val}, 1200, 600);

  // Residual autocorrelation with its confidence bound.
  if (r.models.empty()) return;
  const int lags = r.models[0].residuals.max_lag;
  const double bound = r.models[0].residuals.bound;
  std::vector<double> lag(static_cast<std::size_t>(lags) + 1);
  for (std::size_t k = 0; k < lag.size(); ++k) lag[k] = static_cast<double>(k);
  plot::Panel res{"residual autocorrelation (validation, one-step errors), 99% bound",
                  "lag [samples]", "autocorrelation", {}};
  res.series.push_back({"bound", lag, std::vector<double>(lag.size(), bound), "lines"});
  res.series.push_back({"-bound", lag, std::vector<double>(lag.size(), -bound), "lines"});
  for (const auto& m : r.models) {
    res.series.push_back({m.method, lag,
                          {m.residuals.autocorr.data(), m.residuals.autocorr.data() + lags + 1},
                          "linespoints"});
  }
  plot::render_png(dir + "/residuals.png", {res}, 1000, 500);
}

}  // namespace digitus::tools
