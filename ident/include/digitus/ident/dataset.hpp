#pragma once
// Logged experiments and their preprocessing (paper section 4.1.2: difference the type-1
// finger's position, filter high frequencies, identify, restore the integrator).
// Row k of a data set is (t_k, u_k, y_k): y_k is sampled at tick k, before u_k (held by the
// ZOH over [t_k, t_k+1)) acts, so a sampled plant has at least one sample of delay (nk >= 1).
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace digitus::ident {

/// One single-input single-output experiment, uniformly sampled.
struct Dataset {
  Eigen::VectorXd u;      ///< input (e.g. duty %)
  Eigen::VectorXd y;      ///< output (e.g. degrees)
  double ts = 0.01;       ///< sample time, s
  double t0 = 0.0;        ///< time of the first row, s
  std::string name;       ///< where it came from (file path), for reports
  [[nodiscard]] Eigen::Index size() const { return y.size(); }
  /// Throws DataError: u/y sizes differ, fewer than `min_samples` rows, non-finite values, ts <= 0.
  void validate(Eigen::Index min_samples = 2) const;
};

/// Column names of a logged CSV (header row required; other columns are ignored).
struct CsvColumns {
  std::string time = "t";
  std::string input = "u";
  std::string output = "y";
};

/// Reads a CSV with a header row. Throws FileError (cannot open) or DataError with
/// "<path>:<line>: column '<name>' ..." for a missing column in the header, a row with too few
/// fields, a non-numeric or NaN/inf value, time not increasing, or uneven sampling (a step
/// differing from the first one by more than `ts_tolerance` relative).
Dataset read_csv(const std::string& path, const CsvColumns& cols = {},
                 double ts_tolerance = 1e-3);

/// Writes `t,u,y` with a header (FileError on failure).
void write_csv(const Dataset& d, const std::string& path);

/// Removes the mean (or, with `linear`, the least-squares straight line) from u and y.
Dataset detrend(const Dataset& d, bool linear = false);

/// Output increments for an integrating plant: y'_k = y_k - y_{k-1}, u'_k = u_k, k >= 1
/// (one row shorter; t0 moves one sample).
Dataset difference(const Dataset& d);

/// Zero-phase 2nd-order Butterworth low-pass (bilinear, run forward and backward) applied to
/// both u and y, so that B/A is unchanged. cutoff in Hz, 0 < cutoff < Nyquist.
Dataset lowpass(const Dataset& d, double cutoff_hz);

/// Low-pass at 0.8 x the new Nyquist frequency, then keeps every `factor`-th sample.
Dataset decimate(const Dataset& d, int factor);

/// Splits at floor(fraction * N): first part for identification, the rest for validation.
std::pair<Dataset, Dataset> split(const Dataset& d, double fraction);

/// Plant-agnostic experiment: y_0 = y0, then for k = 0..N-2, y_{k+1} = plant_step(u_k), where
/// plant_step applies u_k for one sample and returns the output measured at the next tick.
Dataset run_experiment(const std::vector<double>& u, double ts,
                       const std::function<double(double u)>& plant_step, double y0 = 0.0);

}  // namespace digitus::ident
