#include "digitus/controller/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::controller {

RunMetrics compute_metrics(const std::vector<double>& w, const std::vector<double>& y,
                           const std::vector<double>& u, double ts, double energy_j,
                           const MetricsOptions& opt) {
  const std::size_t n = w.size();
  if (y.size() != n || u.size() != n || n == 0) {
    throw DataError("compute_metrics: w, y, u must have the same non-zero length (got " +
                    std::to_string(w.size()) + ", " + std::to_string(y.size()) + ", " +
                    std::to_string(u.size()) + ")");
  }
  RunMetrics m;
  m.energy_j = energy_j;
  double se = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double e = w[k] - y[k];
    m.iae += std::abs(e) * ts;
    se += e * e;
    m.max_abs_error = std::max(m.max_abs_error, std::abs(e));
    m.effort_u2 += u[k] * u[k] * ts;
    if (k > 0) m.total_variation_du += std::abs(u[k] - u[k - 1]);
  }
  m.ise = se * ts;
  m.rmse = std::sqrt(se / static_cast<double>(n));

  auto first_departure = [&](const std::vector<double>& s, double thr) -> long {
    for (std::size_t k = 0; k < n; ++k) {
      if (std::abs(s[k] - s[0]) > thr) return static_cast<long>(k);
    }
    return -1;
  };
  const long kw = first_departure(w, 0.0);
  const long ky = first_departure(y, opt.move_threshold);
  if (kw >= 0 && ky >= 0) m.lead_s = static_cast<double>(kw - ky) * ts;

  const auto [wmin, wmax] = std::minmax_element(w.begin(), w.end());
  const double range = *wmax - *wmin;
  if (range > 0) {
    const auto [ymin, ymax] = std::minmax_element(y.begin(), y.end());
    const double out = std::max({0.0, *ymax - *wmax, *wmin - *ymin});
    m.overshoot = 100.0 * out / range;
  }
  return m;
}

nlohmann::json to_json(const RunMetrics& m) {
  return {{"iae", m.iae},
          {"ise", m.ise},
          {"rmse", m.rmse},
          {"max_abs_error", m.max_abs_error},
          {"energy_j", m.energy_j},
          {"effort_u2", m.effort_u2},
          {"total_variation_du", m.total_variation_du},
          {"lead_s", m.lead_s},
          {"overshoot", m.overshoot}};
}

}  // namespace digitus::controller
