#include "digitus/controller/poly.hpp"

#include <cmath>

#include "digitus/common/error.hpp"

namespace digitus::controller {

Poly conv(const Poly& a, const Poly& b) {
  if (a.size() == 0 || b.size() == 0) return Poly();
  Poly c = Poly::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    for (Eigen::Index j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

Poly delta() { return (Poly(2) << 1.0, -1.0).finished(); }

std::vector<std::complex<double>> roots(const Poly& p) {
  Eigen::Index n = p.size();
  while (n > 0 && p[n - 1] == 0.0) --n;  // trailing zeros are pure delays
  Eigen::Index lead = 0;
  while (lead < n && p[lead] == 0.0) ++lead;  // leading zeros lower the degree
  if (lead >= n) throw ModelError("roots: the polynomial is identically zero");
  const Eigen::Index deg = n - 1 - lead;
  std::vector<std::complex<double>> r;
  if (deg == 0) return r;
  // Companion matrix of the monic polynomial z^deg + c1 z^(deg-1) + ... + c_deg.
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(deg, deg);
  for (Eigen::Index k = 0; k < deg; ++k) comp(0, k) = -p[lead + 1 + k] / p[lead];
  for (Eigen::Index k = 1; k < deg; ++k) comp(k, k - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  for (Eigen::Index k = 0; k < deg; ++k) r.push_back(es.eigenvalues()[k]);
  return r;
}

bool is_stable(const Poly& p, double radius) {
  for (const auto& z : roots(p)) {
    if (std::abs(z) >= radius) return false;
  }
  return true;
}

std::complex<double> eval_unit_circle(const Poly& p, double w) {
  std::complex<double> s = 0.0;
  const std::complex<double> zinv = std::polar(1.0, -w);
  std::complex<double> zk = 1.0;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    s += p[k] * zk;
    zk *= zinv;
  }
  return s;
}

std::complex<double> freq_response(const Poly& a, const Poly& b, int nk, double w) {
  return std::polar(1.0, -w * nk) * eval_unit_circle(b, w) / eval_unit_circle(a, w);
}

Eigen::VectorXd simulate(const Poly& a, const Poly& b, int nk, const Eigen::VectorXd& u) {
  if (a.size() == 0 || a[0] == 0.0) throw ModelError("simulate: A(0) must be non-zero");
  const Eigen::Index n = u.size();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    double acc = 0.0;
    for (Eigen::Index j = 0; j < b.size(); ++j) {
      const Eigen::Index k = t - nk - j;
      if (k >= 0) acc += b[j] * u[k];
    }
    for (Eigen::Index i = 1; i < a.size(); ++i) {
      if (t - i >= 0) acc -= a[i] * y[t - i];
    }
    y[t] = acc / a[0];
  }
  return y;
}

Eigen::VectorXd step_response(const Poly& a, const Poly& b, int nk, int n) {
  return simulate(a, b, nk, Eigen::VectorXd::Ones(n));
}

}  // namespace digitus::controller
