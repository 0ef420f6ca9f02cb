#pragma once
// Figures of merit of a closed-loop run (sampled at Ts): tracking, effort, energy, lead.
#include <vector>

#include <nlohmann/json.hpp>

namespace digitus::controller {

struct RunMetrics {
  double iae = 0;                 ///< sum |e| Ts, deg s
  double ise = 0;                 ///< sum e^2 Ts, deg^2 s
  double rmse = 0;                ///< sqrt(mean e^2), deg
  double max_abs_error = 0;       ///< max |e|, deg
  double energy_j = 0;            ///< electrical energy drawn from the battery, J (from the plant)
  double effort_u2 = 0;           ///< sum u^2 Ts, %^2 s
  double total_variation_du = 0;  ///< sum |u(k) - u(k-1)|, %
  double lead_s = 0;              ///< t(w starts moving) - t(y starts moving): > 0 = y moves first
  double overshoot = 0;           ///< % of the set-point range by which y leaves that range
};

struct MetricsOptions {
  /// y "starts moving" when it departs from its first value by more than this (deg); w when it
  /// departs from its first value at all.
  double move_threshold = 1.0;
};

/// Metrics of equally sampled w (set point), y (measured output), u (input); e = w - y.
/// energy_j is taken as given (the plant integrates it). Throws DataError on size mismatch.
RunMetrics compute_metrics(const std::vector<double>& w, const std::vector<double>& y,
                           const std::vector<double>& u, double ts, double energy_j,
                           const MetricsOptions& opt = {});

nlohmann::json to_json(const RunMetrics& m);

}  // namespace digitus::controller
