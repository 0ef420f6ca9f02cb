// Output error and ARMAX prediction-error minimisation by Levenberg–Marquardt
// (Ljung 1999, sections 10.2-10.3; paper sections 3.2.1-3.2.2).
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"
#include "digitus/ident/methods.hpp"
#include "tsqr.hpp"

namespace digitus::ident {
namespace {

using controller::simulate;

// x delayed by k samples with zero fill.
Eigen::VectorXd shift(const Eigen::VectorXd& x, Eigen::Index k) {
  Eigen::VectorXd o = Eigen::VectorXd::Zero(x.size());
  if (k < x.size()) o.tail(x.size() - k) = x.head(x.size() - k);
  return o;
}

// 1/den applied to x (zero initial state).
Eigen::VectorXd inv_filter(const Poly& den, const Eigen::VectorXd& x) {
  return simulate(den, Poly::Ones(1), 0, x);
}

Poly poly_from_roots(const std::vector<std::complex<double>>& r) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& z : r) {
    std::vector<std::complex<double>> n(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      n[i] += c[i];
      n[i + 1] -= z * c[i];
    }
    c = n;
  }
  Poly p(static_cast<Eigen::Index>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) p[static_cast<Eigen::Index>(i)] = c[i].real();
  return p;
}

// Reflects roots outside the circle of radius `rmax` into it (z -> rmax^2 / conj z); same
// spectrum magnitude shape, a stable starting point for the searches.
Poly stabilise(const Poly& p, double rmax, bool* changed) {
  if (p.size() <= 1) return p;
  auto r = controller::roots(p);
  bool any = false;
  for (auto& z : r) {
    if (std::abs(z) >= rmax) {
      z = rmax * rmax / std::conj(z) * 0.999;
      any = true;
    }
  }
  if (changed) *changed = any;
  if (!any) return p;
  Poly q = poly_from_roots(r);
  if (q.size() < p.size()) {  // roots() drops trailing zero coefficients
    Poly z = Poly::Zero(p.size());
    z.head(q.size()) = q;
    q = z;
  }
  return q;
}

struct LmProblem {
  // Residual and Jacobian at theta; returns false if theta is not admissible (unstable).
  std::function<bool(const Eigen::VectorXd& theta, Eigen::VectorXd& e, Eigen::MatrixXd* jac)> eval;
};

struct LmResult {
  Eigen::VectorXd theta;
  double cost = 0.0;
  int iterations = 0;
  bool converged = false;
  double condition = 1.0;
  Eigen::MatrixXd covariance;
};

// Levenberg–Marquardt with Marquardt's diagonal scaling (Ljung 1999, section 10.2). Each
// iteration factors [J | e] once (blocked QR): J = Q R, and min ||e + J d||^2 + mu ||D d||^2
// equals min ||R d + Q^T e||^2 + mu ||D d||^2 + const, so every damping trial is a 2p x p QR.
LmResult levenberg_marquardt(const LmProblem& prob, Eigen::VectorXd theta, const SearchOptions& opt) {
  Eigen::VectorXd e;
  Eigen::MatrixXd jac;
  LmResult out;
  if (!prob.eval(theta, e, &jac)) throw ModelError("prediction-error search: inadmissible start");
  double cost = e.squaredNorm();
  double mu = 1e-3;
  const Eigen::Index p = theta.size();
  const Eigen::Index n = e.size();
  auto factor = [&]() {
    return detail::tsqr_r(n, p + 1, [&](Eigen::Index first, Eigen::Index rows, auto& blk) {
      blk.leftCols(p) = jac.middleRows(first, rows);
      blk.col(p) = e.segment(first, rows);
    });
  };
  Eigen::MatrixXd rr = factor();
  Eigen::MatrixXd small(2 * p, p);
  Eigen::VectorXd rhs(2 * p);
  Eigen::VectorXd e_try;
  int it = 0;
  constexpr int kMaxTrials = 12;
  for (; it < opt.max_iterations; ++it) {
    const Eigen::MatrixXd r = rr.topLeftCorner(p, p);
    const Eigen::VectorXd qte = rr.col(p).head(p);
    Eigen::VectorXd d = r.colwise().norm().transpose();  // column norms of J
    for (Eigen::Index i = 0; i < p; ++i) d[i] = std::max(d[i], 1e-12);
    bool accepted = false;
    for (int tries = 0; tries < kMaxTrials && !accepted; ++tries) {
      small.topRows(p) = r;
      small.bottomRows(p) = (std::sqrt(mu) * d).asDiagonal();
      rhs.head(p) = -qte;
      rhs.tail(p).setZero();
      const Eigen::VectorXd step = small.householderQr().solve(rhs);
      const Eigen::VectorXd cand = theta + step;
      if (prob.eval(cand, e_try, nullptr) && e_try.squaredNorm() < cost) {
        const double new_cost = e_try.squaredNorm();
        const double rel = (cost - new_cost) / std::max(cost, 1e-300);
        theta = cand;
        cost = new_cost;
        prob.eval(theta, e, &jac);
        rr = factor();
        mu = std::max(mu / 10.0, 1e-12);
        accepted = true;
        if (rel < opt.tolerance) out.converged = true;
      } else {
        mu *= 10.0;
      }
    }
    if (!accepted) {  // no decrease along any damped step: at a (local) minimum
      out.converged = true;
      break;
    }
    if (out.converged) {
      ++it;
      break;
    }
  }
  out.theta = theta;
  out.cost = cost;
  out.iterations = it;
  const Eigen::MatrixXd r = rr.topLeftCorner(p, p);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(r);
  const auto& sv = svd.singularValues();
  out.condition = sv[sv.size() - 1] > 0 ? sv[0] / sv[sv.size() - 1]
                                        : std::numeric_limits<double>::infinity();
  if (std::isfinite(out.condition)) {
    const double s2 = cost / static_cast<double>(std::max<Eigen::Index>(1, n - p));
    const Eigen::MatrixXd rinv =
        r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
    out.covariance = s2 * rinv * rinv.transpose();
  }
  return out;
}

// What every Levenberg-Marquardt fit reports beside its polynomials: delay, iterations,
// conditioning, covariance, noise variance (cost / N) and the warnings, one more when the
// search did not converge.
void fill_fit(Estimate& out, const LmResult& r, int nk, std::size_t n,
              const std::vector<std::string>& warnings, const char* method, int max_iterations) {
  out.nk = nk;
  out.iterations = r.iterations;
  out.condition = r.condition;
  out.covariance = r.covariance;
  out.noise_variance = r.cost / static_cast<double>(n);
  out.warnings = warnings;
  if (!r.converged) {
    out.warnings.push_back(std::string(method) + ": no convergence in " +
                           std::to_string(max_iterations) + " iterations");
  }
}


void check_sizes(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s, int extra,
                 const char* who) {
  s.validate();
  if (y.size() != u.size()) throw DataError(std::string(who) + ": y and u sizes differ");
  if (y.size() < 4 * (s.na + s.nb + extra) + s.nk + 10) {
    throw DataError(std::string(who) + ": " + std::to_string(y.size()) +
                    " samples are too few for the structure");
  }
}

}  // namespace

Estimate oe(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s,
            const SearchOptions& opt) {
  check_sizes(y, u, s, 0, "oe");
  const int nf = s.na, nb = s.nb, nk = s.nk;
  // Start: IV (consistent under coloured noise) or ARX, with F reflected inside the circle.
  Estimate start = opt.iv_start ? iv(y, u, s) : arx(y, u, s);
  std::vector<std::string> warnings = start.warnings;
  bool changed = false;
  const Poly f0 = stabilise(start.a, 0.99, &changed);
  if (changed) warnings.push_back("oe: the initial F was unstable and has been reflected");
  Eigen::VectorXd theta(nf + nb);
  theta.head(nf) = f0.tail(nf);
  theta.tail(nb) = start.b;

  LmProblem prob;
  prob.eval = [&](const Eigen::VectorXd& th, Eigen::VectorXd& e, Eigen::MatrixXd* jac) {
    Poly f = Poly::Ones(nf + 1);
    f.tail(nf) = th.head(nf);
    if (nf > 0 && !controller::is_stable(f)) return false;  // keep the simulation stable
    const Poly b = th.tail(nb);
    const Eigen::VectorXd yhat = simulate(f, b, nk, u);
    e = y - yhat;
    if (jac) {
      // e = y - B/F u: de/db_j = -(1/F) u(t-nk-j), de/df_i = (1/F) yhat(t-i).
      jac->resize(y.size(), nf + nb);
      const Eigen::VectorXd uf = simulate(f, Poly::Ones(1), nk, u);
      const Eigen::VectorXd yf = inv_filter(f, yhat);
      for (int i = 1; i <= nf; ++i) jac->col(i - 1) = shift(yf, i);
      for (int j = 0; j < nb; ++j) jac->col(nf + j) = -shift(uf, j);
    }
    return e.allFinite();
  };
  const LmResult r = levenberg_marquardt(prob, theta, opt);
  Estimate out;
  out.a = Poly::Ones(nf + 1);
  out.a.tail(nf) = r.theta.head(nf);
  out.b = r.theta.tail(nb);
  out.c = out.a;  // OE noise model H = 1, written as C = A in A y = B u + C e
  fill_fit(out, r, nk, y.size(), warnings, "oe", opt.max_iterations);
  return out;
}

Estimate pem_armax(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s, int nc,
                   const SearchOptions& opt) {
  if (nc < 0 || nc > 20) throw ConfigError("pem: nc must be in 0..20, got " + std::to_string(nc));
  check_sizes(y, u, s, nc, "pem");
  if (nc == 0) return arx(y, u, s);
  const int na = s.na, nb = s.nb, nk = s.nk;
  // Hannan–Rissanen start: innovations from a long ARX, then a linear regression on them.
  const int lo = std::max(10, 2 * (na + nb + nc));
  const Structure slong{lo, lo, nk};
  std::vector<std::string> warnings;
  Eigen::VectorXd ehat = Eigen::VectorXd::Zero(y.size());
  {
    const Estimate l = arx(y, u, slong);
    const Eigen::VectorXd w = simulate(Poly::Ones(1), l.b, nk, u);  // B u(t-nk)
    // e = A y - B u (equation error of the long model).
    for (Eigen::Index t = 0; t < y.size(); ++t) {
      double acc = 0.0;
      for (Eigen::Index i = 0; i < l.a.size() && i <= t; ++i) acc += l.a[i] * y[t - i];
      ehat[t] = acc - w[t];
    }
  }
  // The long model's equation error is valid from t = lo + nk - 1 on.
  const Eigen::Index t0 = std::max<Eigen::Index>(na, nk + nb - 1) + nc + lo + nk;
  const Eigen::Index n = y.size() - t0;
  Eigen::MatrixXd phi(n, na + nb + nc);
  for (int i = 1; i <= na; ++i) phi.col(i - 1) = -y.segment(t0 - i, n);
  for (int j = 0; j < nb; ++j) phi.col(na + j) = u.segment(t0 - nk - j, n);
  for (int k = 1; k <= nc; ++k) phi.col(na + nb + k - 1) = ehat.segment(t0 - k, n);
  Eigen::VectorXd theta = phi.householderQr().solve(y.tail(n));
  {
    Poly c = Poly::Ones(nc + 1);
    c.tail(nc) = theta.tail(nc);
    bool changed = false;
    c = stabilise(c, 0.98, &changed);
    if (changed) warnings.push_back("pem: the initial C was not minimum phase and was reflected");
    theta.tail(nc) = c.tail(nc);
  }

  LmProblem prob;
  prob.eval = [&](const Eigen::VectorXd& th, Eigen::VectorXd& e, Eigen::MatrixXd* jac) {
    Poly a = Poly::Ones(na + 1), c = Poly::Ones(nc + 1);
    a.tail(na) = th.head(na);
    const Poly b = th.segment(na, nb);
    c.tail(nc) = th.tail(nc);
    if (!controller::is_stable(c)) return false;  // the predictor filters by 1/C
    // Equation error w = A y - z^-nk B u, then e = w / C (Ljung eq. 4.18 for ARMAX).
    Eigen::VectorXd w = y;
    for (int i = 1; i <= na; ++i) w += a[i] * shift(y, i);
    w -= simulate(Poly::Ones(1), b, nk, u);
    e = inv_filter(c, w);
    if (jac) {
      jac->resize(y.size(), na + nb + nc);
      const Eigen::VectorXd yc = inv_filter(c, y);
      const Eigen::VectorXd uc = simulate(c, Poly::Ones(1), nk, u);
      const Eigen::VectorXd ec = inv_filter(c, e);
      for (int i = 1; i <= na; ++i) jac->col(i - 1) = shift(yc, i);
      for (int j = 0; j < nb; ++j) jac->col(na + j) = -shift(uc, j);
      for (int k = 1; k <= nc; ++k) jac->col(na + nb + k - 1) = -shift(ec, k);
    }
    return e.allFinite();
  };
  const LmResult r = levenberg_marquardt(prob, theta, opt);
  Estimate out;
  out.a = Poly::Ones(na + 1);
  out.a.tail(na) = r.theta.head(na);
  out.b = r.theta.segment(na, nb);
  out.c = Poly::Ones(nc + 1);
  out.c.tail(nc) = r.theta.tail(nc);
  fill_fit(out, r, nk, y.size(), warnings, "pem", opt.max_iterations);
  return out;
}

}  // namespace digitus::ident

namespace digitus::ident {

Estimate box_jenkins(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s,
                     int nc, int nd, const SearchOptions& opt) {
  if (nc < 0 || nc > 20) throw ConfigError("bj: nc must be in 0..20, got " + std::to_string(nc));
  if (nd < 0 || nd > 20) throw ConfigError("bj: nd must be in 0..20, got " + std::to_string(nd));
  check_sizes(y, u, s, nc + nd, "bj");
  const int nf = s.na, nb = s.nb, nk = s.nk;
  std::vector<std::string> warnings;
  // Start: the deterministic part from OE, the noise model from its residual v = y - B/F u:
  // Hannan–Rissanen for the ARMA D v = C e (long AR for the innovations, then a regression).
  const Estimate e_oe = oe(y, u, s, opt);
  warnings = e_oe.warnings;
  const Eigen::VectorXd v0 = y - simulate(e_oe.a, e_oe.b, nk, u);
  Poly c0 = Poly::Ones(nc + 1), d0 = Poly::Ones(nd + 1);
  if (nc + nd > 0) {
    const int lo = std::max(10, 2 * (nc + nd));
    const Eigen::Index t0 = lo;
    const Eigen::Index n = y.size() - t0;
    Eigen::MatrixXd phi(n, lo);
    for (int i = 1; i <= lo; ++i) phi.col(i - 1) = -v0.segment(t0 - i, n);
    const Eigen::VectorXd ar = phi.householderQr().solve(v0.tail(n));
    Eigen::VectorXd ehat = Eigen::VectorXd::Zero(y.size());
    ehat.tail(n) = v0.tail(n) - phi * ar;
    const Eigen::Index t1 = t0 + std::max(nc, nd);
    const Eigen::Index m = y.size() - t1;
    Eigen::MatrixXd psi(m, nd + nc);
    for (int i = 1; i <= nd; ++i) psi.col(i - 1) = -v0.segment(t1 - i, m);
    for (int k = 1; k <= nc; ++k) psi.col(nd + k - 1) = ehat.segment(t1 - k, m);
    const Eigen::VectorXd th = psi.householderQr().solve(v0.tail(m));
    d0.tail(nd) = th.head(nd);
    c0.tail(nc) = th.tail(nc);
    bool changed = false;
    c0 = stabilise(c0, 0.98, &changed);
    if (changed) warnings.push_back("bj: the initial C was not minimum phase and was reflected");
    d0 = stabilise(d0, 0.995, &changed);
  }
  Eigen::VectorXd theta(nf + nb + nc + nd);
  theta << e_oe.a.tail(nf), e_oe.b, c0.tail(nc), d0.tail(nd);

  auto unpack = [&](const Eigen::VectorXd& th, Poly& f, Poly& b, Poly& c, Poly& d) {
    f = Poly::Ones(nf + 1);
    f.tail(nf) = th.head(nf);
    b = th.segment(nf, nb);
    c = Poly::Ones(nc + 1);
    c.tail(nc) = th.segment(nf + nb, nc);
    d = Poly::Ones(nd + 1);
    d.tail(nd) = th.tail(nd);
  };
  LmProblem prob;
  prob.eval = [&](const Eigen::VectorXd& th, Eigen::VectorXd& e, Eigen::MatrixXd* jac) {
    Poly f, b, c, d;
    unpack(th, f, b, c, d);
    if (nf > 0 && !controller::is_stable(f)) return false;  // simulation stable
    if (nc > 0 && !controller::is_stable(c)) return false;  // predictor filters by 1/C
    // e = D/C (y - w), w = B/F u (Ljung eq. 4.31 and the predictor of section 4.2).
    const Eigen::VectorXd w = simulate(f, b, nk, u);
    const Eigen::VectorXd v = y - w;
    e = simulate(c, d, 0, v);
    if (jac) {
      jac->resize(y.size(), nf + nb + nc + nd);
      // de/df_i = D/(C F) w(t-i); de/db_j = -D/(C F) u(t-nk-j); de/dc_k = -e(t-k)/C;
      // de/dd_k = v(t-k)/C.
      const Eigen::VectorXd gw = simulate(c, d, 0, inv_filter(f, w));
      const Eigen::VectorXd gu = simulate(c, d, 0, simulate(f, Poly::Ones(1), nk, u));
      const Eigen::VectorXd ec = inv_filter(c, e);
      const Eigen::VectorXd vc = inv_filter(c, v);
      for (int i = 1; i <= nf; ++i) jac->col(i - 1) = shift(gw, i);
      for (int j = 0; j < nb; ++j) jac->col(nf + j) = -shift(gu, j);
      for (int k = 1; k <= nc; ++k) jac->col(nf + nb + k - 1) = -shift(ec, k);
      for (int k = 1; k <= nd; ++k) jac->col(nf + nb + nc + k - 1) = shift(vc, k);
    }
    return e.allFinite();
  };
  const LmResult r = levenberg_marquardt(prob, theta, opt);
  Poly f, b, c, d;
  unpack(r.theta, f, b, c, d);
  Estimate out;
  out.a = f;
  out.b = b;
  out.c = controller::conv(c, f);  // A y = B u + (C F / D) e with A = F
  out.d = d;
  fill_fit(out, r, nk, y.size(), warnings, "bj", opt.max_iterations);
  return out;
}

}  // namespace digitus::ident
