#include "digitus/ident/evaluate.hpp"

#include <algorithm>
#include <cmath>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"

namespace digitus::ident {

double fit_percent(const Eigen::VectorXd& y, const Eigen::VectorXd& yhat) {
  if (y.size() != yhat.size() || y.size() == 0) {
    throw DataError("fit_percent: measured and model outputs must have the same non-zero length (" +
                    std::to_string(y.size()) + " vs " + std::to_string(yhat.size()) + ")");
  }
  const double den = (y.array() - y.mean()).matrix().norm();
  if (!(den > 0.0)) throw DataError("fit_percent: the measured output is constant");
  // MATLAB compare / goodnessOfFit 'NRMSE': 100 (1 - ||y - yhat|| / ||y - mean(y)||).
  return 100.0 * (1.0 - (y - yhat).norm() / den);
}

Eigen::VectorXd simulate(const Estimate& m, const Eigen::VectorXd& u) {
  return controller::simulate(m.a, m.b, m.nk, u);
}

Eigen::VectorXd predict_one_step(const Estimate& m, const Eigen::VectorXd& y,
                                 const Eigen::VectorXd& u) {
  if (y.size() != u.size()) throw DataError("predict_one_step: y and u sizes differ");
  // e = D (A y - z^-nk B u) / C; yhat = y - e (Ljung eq. 3.20; D = 1 except Box–Jenkins).
  Eigen::VectorXd w = controller::simulate(Poly::Ones(1), m.a, 0, y);
  w -= controller::simulate(Poly::Ones(1), m.b, m.nk, u);
  const Eigen::VectorXd e = controller::simulate(m.c, m.d, 0, w);
  return y - e;
}

Eigen::VectorXd simulate_estimated_x0(const Estimate& m, const Eigen::VectorXd& y,
                                      const Eigen::VectorXd& u) {
  if (y.size() != u.size()) throw DataError("simulate_estimated_x0: y and u sizes differ");
  const Eigen::VectorXd y0 = simulate(m, u);
  // The past the record does not contain (y and u before t = 0) enters A y = z^-nk B u as a
  // term g(t) supported on t < nx = max(na, nk + nb - 1): the free responses are exactly the
  // span of z^-k / A delta, k = 0..nx-1 (the state of a realisation of order nx).
  const Eigen::Index na = m.a.size() - 1;
  const Eigen::Index nx = std::min<Eigen::Index>(
      std::max<Eigen::Index>(na, m.nk + m.b.size() - 1), y.size());
  if (nx == 0 || y.size() == 0) return y0;
  Eigen::VectorXd imp = Eigen::VectorXd::Zero(y.size());
  imp[0] = 1.0;
  const Eigen::VectorXd g = controller::simulate(m.a, Poly::Ones(1), 0, imp);
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(y.size(), nx);
  for (Eigen::Index k = 0; k < nx; ++k) f.col(k).tail(y.size() - k) = g.head(y.size() - k);
  if (!f.allFinite() || !y0.allFinite()) return Eigen::VectorXd::Constant(y.size(), NAN);
  const Eigen::VectorXd x0 = f.colPivHouseholderQr().solve(y - y0);
  return y0 + f * x0;
}

Eigen::VectorXd integrate(const Eigen::VectorXd& increments, double y0) {
  Eigen::VectorXd p(increments.size() + 1);
  p[0] = y0;
  for (Eigen::Index k = 0; k < increments.size(); ++k) p[k + 1] = p[k] + increments[k];
  return p;
}

ResidualAnalysis analyse_residuals(const Eigen::VectorXd& e, const Eigen::VectorXd& u,
                                   int max_lag) {
  if (e.size() != u.size()) throw DataError("analyse_residuals: e and u sizes differ");
  if (max_lag < 1 || e.size() < 2 * max_lag + 2) {
    throw DataError("analyse_residuals: need max_lag >= 1 and more than 2 max_lag samples");
  }
  const Eigen::Index n = e.size();
  const Eigen::VectorXd ec = e.array() - e.mean();
  const Eigen::VectorXd uc = u.array() - u.mean();
  ResidualAnalysis r;
  r.max_lag = max_lag;
  r.bound = 2.58 / std::sqrt(static_cast<double>(n));  // 99 % of N(0, 1/N)
  const double ree0 = ec.squaredNorm() / static_cast<double>(n);
  const double ruu0 = uc.squaredNorm() / static_cast<double>(n);
  r.autocorr.resize(max_lag + 1);
  for (int k = 0; k <= max_lag; ++k) {
    r.autocorr[k] = ec.head(n - k).dot(ec.tail(n - k)) / static_cast<double>(n) /
                    (ree0 > 0 ? ree0 : 1.0);
  }
  r.crosscorr.resize(2 * max_lag + 1);
  const double norm = std::sqrt(ree0 * ruu0) > 0 ? std::sqrt(ree0 * ruu0) : 1.0;
  for (int k = -max_lag; k <= max_lag; ++k) {
    // r_eu(k) = E e(t) u(t - k): positive k tests the past inputs the model should explain.
    const Eigen::Index a = std::abs(k);
    const double s = k >= 0 ? ec.tail(n - a).dot(uc.head(n - a)) : ec.head(n - a).dot(uc.tail(n - a));
    r.crosscorr[k + max_lag] = s / static_cast<double>(n) / norm;
  }
  r.whiteness_ok = (r.autocorr.tail(max_lag).cwiseAbs().array() <= r.bound).all();
  r.independence_ok = (r.crosscorr.cwiseAbs().array() <= r.bound).all();
  return r;
}

std::vector<std::complex<double>> poles(const Estimate& m) { return controller::roots(m.a); }

std::vector<std::complex<double>> zeros(const Estimate& m) {
  if (m.b.size() == 0 || m.b.cwiseAbs().maxCoeff() == 0.0) return {};
  return controller::roots(m.b);
}

}  // namespace digitus::ident
