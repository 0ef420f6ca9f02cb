#pragma once
// Test helpers: an independent difference-equation simulator (written out, not the library's)
// and seeded signals.
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

namespace digitus::ident::test {

#ifdef DIGITUS_SHARED_DATA
/// The real DC-motor PRBS recording of ../shared/data, or "" after a visible skip
/// ("SKIPPED: ...", which CTest reports as skipped) when it is missing.
inline std::string dcmotor_recording_or_skip() {
  const std::string path = std::string(DIGITUS_SHARED_DATA) + "/dcmotor_prbs_open_exp.csv";
  if (std::ifstream(path)) return path;
  WARN("SKIPPED: shared data missing: " << path);
  return {};
}
#endif

/// y(t) = -sum a_i y(t-i) + sum b_j u(t-nk-j) + v(t), a[0] = 1 assumed, zero initial state.
inline Eigen::VectorXd diff_eq(const std::vector<double>& a, const std::vector<double>& b, int nk,
                               const Eigen::VectorXd& u, const Eigen::VectorXd* v = nullptr) {
  const Eigen::Index n = u.size();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    double acc = v ? (*v)[t] : 0.0;
    for (std::size_t i = 1; i < a.size(); ++i) {
      if (t >= static_cast<Eigen::Index>(i)) acc -= a[i] * y[t - static_cast<Eigen::Index>(i)];
    }
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Eigen::Index k = t - nk - static_cast<Eigen::Index>(j);
      if (k >= 0) acc += b[j] * u[k];
    }
    y[t] = acc;
  }
  return y;
}

/// Seeded random binary signal +-1 held for `hold` samples.
inline Eigen::VectorXd rbs(Eigen::Index n, unsigned seed, int hold = 1) {
  std::mt19937 g(seed);
  std::bernoulli_distribution b(0.5);
  Eigen::VectorXd u(n);
  double level = 1.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k % hold == 0) level = b(g) ? 1.0 : -1.0;
    u[k] = level;
  }
  return u;
}

/// Seeded white Gaussian noise.
inline Eigen::VectorXd white(Eigen::Index n, unsigned seed, double sigma) {
  std::mt19937 g(seed);
  std::normal_distribution<double> d(0.0, sigma);
  Eigen::VectorXd v(n);
  for (Eigen::Index k = 0; k < n; ++k) v[k] = d(g);
  return v;
}

}  // namespace digitus::ident::test
