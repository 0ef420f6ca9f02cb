#include "digitus/ident/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "digitus/common/csv.hpp"
#include "digitus/common/error.hpp"

namespace digitus::ident {
namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

// Zero-phase filter: run the biquad forward, reverse, run again, reverse (filtfilt without
// edge padding beyond a steady initial state at the first sample).
Eigen::VectorXd filtfilt_biquad(const Eigen::VectorXd& x, const double b[3], const double a[3]) {
  auto run = [&](const Eigen::VectorXd& in) {
    Eigen::VectorXd out(in.size());
    if (in.size() == 0) return out;
    // Start in steady state at in[0] (DC gain of the low-pass is 1).
    double x1 = in[0], x2 = in[0], y1 = in[0], y2 = in[0];
    for (Eigen::Index k = 0; k < in.size(); ++k) {
      const double yk = b[0] * in[k] + b[1] * x1 + b[2] * x2 - a[1] * y1 - a[2] * y2;
      x2 = x1;
      x1 = in[k];
      y2 = y1;
      y1 = yk;
      out[k] = yk;
    }
    return out;
  };
  Eigen::VectorXd f = run(x);
  Eigen::VectorXd r = f.reverse();
  Eigen::VectorXd g = run(r);
  return g.reverse();
}

}  // namespace

void Dataset::validate(Eigen::Index min_samples) const {
  const std::string where = name.empty() ? std::string("data set") : name;
  if (u.size() != y.size()) {
    throw DataError(where + ": u has " + std::to_string(u.size()) + " samples, y has " +
                    std::to_string(y.size()));
  }
  if (y.size() < min_samples) {
    throw DataError(where + ": " + std::to_string(y.size()) + " samples, at least " +
                    std::to_string(min_samples) + " needed");
  }
  if (!(ts > 0.0) || !std::isfinite(ts)) {
    throw DataError(where + ": sample time must be > 0, got " + fmt(ts));
  }
  for (Eigen::Index k = 0; k < y.size(); ++k) {
    if (!std::isfinite(u[k]) || !std::isfinite(y[k])) {
      throw DataError(where + ": sample " + std::to_string(k) + " is not finite");
    }
  }
}

Dataset read_csv(const std::string& path, const CsvColumns& cols, double ts_tolerance) {
  const csv::Table tab = csv::read_file(path, {}, "data file");
  const std::size_t it = tab.column(cols.time, "time"), iu = tab.column(cols.input, "input"),
                    iy = tab.column(cols.output, "output");
  const std::size_t need = std::max({it, iu, iy}) + 1;
  std::vector<double> t, u, y;
  double first_dt = 0.0;
  for (const csv::Row& r : tab.rows) {
    tab.require_cells(r, need, true);
    const double tv = tab.number(r, it), uv = tab.number(r, iu), yv = tab.number(r, iy);
    if (!t.empty()) {
      const double dt = tv - t.back();
      if (!(dt > 0.0)) {
        tab.fail(r, it, "column '" + cols.time + "': time " + fmt(tv) +
                            " is not greater than the previous row's " + fmt(t.back()) +
                            " (time must increase)");
      }
      if (t.size() == 1) {
        first_dt = dt;
      } else if (std::abs(dt - first_dt) > ts_tolerance * first_dt) {
        tab.fail(r, it, "column '" + cols.time + "': step " + fmt(dt) +
                            " s differs from the sample time " + fmt(first_dt) +
                            " s of the first rows (uneven sampling; resample the log first)");
      }
    }
    t.push_back(tv);
    u.push_back(uv);
    y.push_back(yv);
  }
  if (t.size() < 2) throw DataError(path + ": fewer than two data rows");
  Dataset d;
  d.name = path;
  d.t0 = t.front();
  // Sample time from the whole record: robust to rounding of the printed times.
  d.ts = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  d.u = Eigen::Map<Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  d.y = Eigen::Map<Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  return d;
}

void write_csv(const Dataset& d, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw FileError("cannot write data file " + path);
  out << "t,u,y\n" << std::setprecision(12);
  for (Eigen::Index k = 0; k < d.size(); ++k) {
    out << d.t0 + d.ts * static_cast<double>(k) << "," << d.u[k] << "," << d.y[k] << "\n";
  }
  if (!out) throw FileError("error while writing data file " + path);
}

Dataset detrend(const Dataset& d, bool linear) {
  Dataset o = d;
  const Eigen::Index n = d.size();
  if (n == 0) return o;
  if (!linear) {
    o.u.array() -= d.u.mean();
    o.y.array() -= d.y.mean();
    return o;
  }
  Eigen::MatrixXd X(n, 2);
  X.col(0).setOnes();
  X.col(1) = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1));
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  o.u -= X * qr.solve(d.u);
  o.y -= X * qr.solve(d.y);
  return o;
}

Dataset difference(const Dataset& d) {
  d.validate(2);
  Dataset o = d;
  const Eigen::Index n = d.size() - 1;
  o.y = d.y.tail(n) - d.y.head(n);
  o.u = d.u.tail(n);
  o.t0 = d.t0 + d.ts;
  return o;
}

Dataset lowpass(const Dataset& d, double cutoff_hz) {
  const double nyq = 0.5 / d.ts;
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < nyq)) {
    throw ConfigError("lowpass: cutoff must be in (0, " + fmt(nyq) + ") Hz (Nyquist), got " +
                      fmt(cutoff_hz));
  }
  // 2nd-order Butterworth by the bilinear transform with prewarping.
  const double k = std::tan(M_PI * cutoff_hz * d.ts);
  const double q = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + q * k + k * k);
  const double b[3] = {k * k * norm, 2.0 * k * k * norm, k * k * norm};
  const double a[3] = {1.0, 2.0 * (k * k - 1.0) * norm, (1.0 - q * k + k * k) * norm};
  Dataset o = d;
  o.u = filtfilt_biquad(d.u, b, a);
  o.y = filtfilt_biquad(d.y, b, a);
  return o;
}

Dataset decimate(const Dataset& d, int factor) {
  if (factor < 1) throw ConfigError("decimate: factor must be >= 1, got " + std::to_string(factor));
  if (factor == 1) return d;
  const Dataset f = lowpass(d, 0.8 * 0.5 / (d.ts * factor));
  Dataset o;
  o.name = d.name;
  o.t0 = d.t0;
  o.ts = d.ts * factor;
  const Eigen::Index n = (d.size() + factor - 1) / factor;
  o.u.resize(n);
  o.y.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    o.u[k] = f.u[k * factor];
    o.y[k] = f.y[k * factor];
  }
  return o;
}

std::pair<Dataset, Dataset> split(const Dataset& d, double fraction) {
  if (!(fraction > 0.0 && fraction < 1.0)) {
    throw ConfigError("split: fraction must be in (0, 1), got " + fmt(fraction));
  }
  const Eigen::Index n1 = static_cast<Eigen::Index>(std::floor(fraction * d.size()));
  if (n1 < 2 || d.size() - n1 < 2) throw DataError("split: too few samples to split");
  Dataset a = d, b = d;
  a.u = d.u.head(n1);
  a.y = d.y.head(n1);
  b.u = d.u.tail(d.size() - n1);
  b.y = d.y.tail(d.size() - n1);
  b.t0 = d.t0 + d.ts * static_cast<double>(n1);
  a.name = d.name + "[0:" + std::to_string(n1) + "]";
  b.name = d.name + "[" + std::to_string(n1) + ":" + std::to_string(d.size()) + "]";
  return {a, b};
}

Dataset run_experiment(const std::vector<double>& u, double ts,
                       const std::function<double(double u)>& plant_step, double y0) {
  if (!(ts > 0.0)) throw ConfigError("run_experiment: ts must be > 0");
  if (!plant_step) throw ConfigError("run_experiment: plant_step is empty");
  Dataset d;
  d.ts = ts;
  d.name = "experiment";
  const auto n = static_cast<Eigen::Index>(u.size());
  d.u = Eigen::Map<const Eigen::VectorXd>(u.data(), n);
  d.y.resize(n);
  if (n == 0) return d;
  d.y[0] = y0;
  for (Eigen::Index k = 0; k + 1 < n; ++k) d.y[k + 1] = plant_step(u[static_cast<std::size_t>(k)]);
  return d;
}

}  // namespace digitus::ident
