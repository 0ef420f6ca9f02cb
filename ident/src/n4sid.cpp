// Subspace identification, SISO, deterministic-stochastic (Van Overschee & De Moor,
// "Subspace Identification for Linear Systems", Kluwer 1996, ch. 4: the unifying theorem 4.1
// with the weightings of N4SID, MOESP and CVA, table in section 4.3.4; "N4SID", Automatica
// 30(1), 1994).
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"
#include "digitus/ident/methods.hpp"
#include "tsqr.hpp"

namespace digitus::ident {
namespace {

constexpr double kPinvTol = 1e-12;
// Cholesky of the Hankel Gram matrix is used when every row adds at least this much of its own
// norm (sine of its angle to the previous rows); below, the Gram matrix's squared condition
// number would cost digits and the blocked QR of the Hankel matrix itself is used instead.
constexpr double kCholeskyMinSine = 1e-4;

Poly poly_from_roots(const std::vector<std::complex<double>>& r) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& z : r) {
    std::vector<std::complex<double>> m(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      m[i] += c[i];
      m[i + 1] -= z * c[i];
    }
    c = m;
  }
  Poly p(static_cast<Eigen::Index>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) p[static_cast<Eigen::Index>(i)] = c[i].real();
  return p;
}

std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& a) {
  std::vector<std::complex<double>> z;
  if (a.rows() == 0) return z;
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
  for (Eigen::Index k = 0; k < a.rows(); ++k) z.push_back(es.eigenvalues()[k]);
  return z;
}

double max_modulus(const std::vector<std::complex<double>>& z) {
  double m = 0.0;
  for (const auto& v : z) m = std::max(m, std::abs(v));
  return m;
}

Eigen::MatrixXd pinv(const Eigen::MatrixXd& m, double rel_tol) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  const double tol = s.size() ? rel_tol * s[0] : 0.0;
  Eigen::VectorXd sinv(s.size());
  for (Eigen::Index k = 0; k < s.size(); ++k) sinv[k] = s[k] > tol ? 1.0 / s[k] : 0.0;
  return svd.matrixV() * sinv.asDiagonal() * svd.matrixU().transpose();
}

// S(a, b) = sum_{c < j} x(c + a) w(c + b) for a, b < m: the first row and column by dot
// products, the rest by the recursion along the diagonals
// S(a, b) = S(a-1, b-1) - x(a-1) w(b-1) + x(a-1+j) w(b-1+j)   (O(m j) instead of O(m^2 j)).
Eigen::MatrixXd lagged_products(const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::Index m,
                                Eigen::Index j, bool symmetric) {
  Eigen::MatrixXd s(m, m);
  for (Eigen::Index b = 0; b < m; ++b) s(0, b) = x.head(j).dot(w.segment(b, j));
  for (Eigen::Index a = 1; a < m; ++a) {
    s(a, 0) = symmetric ? s(0, a) : x.segment(a, j).dot(w.head(j));
  }
  for (Eigen::Index a = 1; a < m; ++a) {
    for (Eigen::Index b = 1; b < m; ++b) {
      s(a, b) = s(a - 1, b - 1) - x[a - 1] * w[b - 1] + x[a - 1 + j] * w[b - 1 + j];
    }
  }
  return s;
}

// Lagged products of u and y for every horizon up to m / 2 with j Hankel columns.
struct Lagged {
  Eigen::MatrixXd uu, uy, yy;
  Eigen::Index j = 0;
};

Lagged lagged(const Eigen::VectorXd& u, const Eigen::VectorXd& y, Eigen::Index m, Eigen::Index j) {
  return {lagged_products(u, u, m, j, true), lagged_products(u, y, m, j, false),
          lagged_products(y, y, m, j, true), j};
}

// Row r of H = [Uf; Up; Yp; Yf] (4i x j) is signal sig (0 = u, 1 = y) from offset off:
// H(r, c) = sig(c + off).
void row_of(int r, int i, int& sig, int& off) {
  const int blk = r / i, k = r % i;
  sig = blk < 2 ? 0 : 1;
  off = (blk == 0 || blk == 3) ? i + k : k;
}

// L of the LQ decomposition H = L Q^T (4i x 4i lower triangular), from the Cholesky factor of
// H H^T when that is well conditioned (SLICOT IB01MD's default 'C' algorithm does the same),
// otherwise from the blocked Householder QR of H^T.
Eigen::MatrixXd hankel_l(const Eigen::VectorXd& u, const Eigen::VectorXd& y, int i,
                         const Lagged* g) {
  const int m = 4 * i;
  const Eigen::Index j = y.size() - 2 * i + 1;
  if (g != nullptr) {
    // g may hold the sums over fewer columns (those of a larger horizon): the missing columns
    // c = g->j .. j-1 are added term by term, so the Gram matrix is exactly H H^T.
    Eigen::MatrixXd gram(m, m);
    const Eigen::VectorXd* sig[2] = {&u, &y};
    for (int p = 0; p < m; ++p) {
      int sp = 0, op = 0;
      row_of(p, i, sp, op);
      for (int q = 0; q <= p; ++q) {
        int sq = 0, oq = 0;
        row_of(q, i, sq, oq);
        double v = sp == 0 ? (sq == 0 ? g->uu(op, oq) : g->uy(op, oq))
                           : (sq == 0 ? g->uy(oq, op) : g->yy(op, oq));
        for (Eigen::Index c = g->j; c < j; ++c) v += (*sig[sp])[c + op] * (*sig[sq])[c + oq];
        gram(p, q) = v;
        gram(q, p) = v;
      }
    }
    Eigen::LLT<Eigen::MatrixXd> llt(gram);
    if (llt.info() == Eigen::Success) {
      Eigen::MatrixXd l = llt.matrixL();
      bool ok = true;
      for (int k = 0; k < m && ok; ++k) {
        ok = gram(k, k) > 0.0 && l(k, k) > kCholeskyMinSine * std::sqrt(gram(k, k));
      }
      if (ok) return l;
    }
  }
  const Eigen::MatrixXd rt =
      detail::tsqr_r(j, m, [&](Eigen::Index first, Eigen::Index rows, auto& blk) {
        for (int r = 0; r < i; ++r) {
          blk.col(r) = u.segment(first + i + r, rows);          // Uf
          blk.col(i + r) = u.segment(first + r, rows);          // Up
          blk.col(2 * i + r) = y.segment(first + r, rows);      // Yp
          blk.col(3 * i + r) = y.segment(first + i + r, rows);  // Yf
        }
      });
  return rt.transpose();
}

// The weighted oblique projection W1 O_i W2 and its SVD (book, theorem 4.1). With
// Uf = L11 Q1^T, Wp = [Up; Yp] = L21 Q1^T + L22 Q2^T, Yf = L31 Q1^T + L32 Q2^T + L33 Q3^T:
//   O_i = Yf /_Uf Wp = L32 L22^+ Wp                         (eq. 1.7 with the LQ blocks)
//   N4SID: W1 = I, W2 = I           -> SVD of L32 L22^+ [L21 L22]
//   MOESP: W1 = I, W2 = Pi_Uf-perp  -> O_i Pi = L32 L22^+ L22 Q2^T: SVD of L32 L22^+ L22
//   CVA:   W1 = ((Yf/Uf-perp)(Yf/Uf-perp)^T)^-1/2, W2 = Pi_Uf-perp, with
//          (Yf/Uf-perp)(Yf/Uf-perp)^T = L32 L32^T + L33 L33^T = Lc Lc^T: SVD of Lc^-1 L32 L22^+ L22
//          (its singular values are the canonical correlations, <= 1).
// Returns Gamma_i's column basis W1^-1 U (all columns) and the singular values.
struct Projection {
  Eigen::MatrixXd w1inv_u;  // W1^-1 U
  Eigen::VectorXd sv;
};

Projection project(const Eigen::MatrixXd& l, int i, SubspaceWeighting w) {
  const Eigen::MatrixXd l21 = l.block(i, 0, 2 * i, i);
  const Eigen::MatrixXd l22 = l.block(i, i, 2 * i, 2 * i);
  const Eigen::MatrixXd l32 = l.block(3 * i, i, i, 2 * i);
  const Eigen::MatrixXd l33 = l.block(3 * i, 3 * i, i, i);
  // L22 is triangular: when it is well conditioned L22^+ = L22^-1 by substitution and
  // L32 L22^+ L22 = L32; a rank-deficient L22 (noise-free data) takes the pseudo-inverse.
  const Eigen::VectorXd d22 = l22.diagonal().cwiseAbs();
  const bool regular = d22.minCoeff() > 1e-8 * d22.maxCoeff();
  Eigen::MatrixXd o;
  Eigen::MatrixXd lc;
  if (w == SubspaceWeighting::kN4sid) {
    o.resize(i, 3 * i);
    if (regular) {
      // k = L32 L22^-1, i.e. k L22 = L32: k^T = L22^-T L32^T.
      const Eigen::MatrixXd kt =
          l22.transpose().triangularView<Eigen::Upper>().solve(l32.transpose());
      o << kt.transpose() * l21, l32;
    } else {
      const Eigen::MatrixXd k = l32 * pinv(l22, kPinvTol);
      o << k * l21, k * l22;
    }
  } else {
    o = regular ? l32 : Eigen::MatrixXd(l32 * pinv(l22, kPinvTol) * l22);
    if (w == SubspaceWeighting::kCva) {
      Eigen::MatrixXd m = l32 * l32.transpose() + l33 * l33.transpose();
      // Noise-free data make m singular (rank n): a relative ridge keeps W1 invertible; the
      // column space of W1^-1 U1 (Gamma_i) does not depend on W1 when O_i has rank n.
      m.diagonal().array() += 1e-12 * m.trace() / i + std::numeric_limits<double>::min();
      Eigen::LLT<Eigen::MatrixXd> llt(m);
      lc = llt.matrixL();
      o = lc.triangularView<Eigen::Lower>().solve(o);
    }
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(o, Eigen::ComputeThinU);
  Projection p;
  p.sv = svd.singularValues();
  p.w1inv_u = w == SubspaceWeighting::kCva ? Eigen::MatrixXd(lc * svd.matrixU())
                                           : Eigen::MatrixXd(svd.matrixU());
  return p;
}

int order_from_gap(const Eigen::VectorXd& sv, int max_order) {
  // Largest gap of the log singular values among orders 1..max_order (book, section 4.3.3:
  // the order is the number of singular values that differ from the noise floor).
  int n = 1;
  double best = -1.0;
  const double floor = std::max(sv[0], 1e-300) * 1e-15;
  for (int k = 1; k <= std::min<int>(max_order, static_cast<int>(sv.size()) - 1); ++k) {
    const double gap = std::log(std::max(sv[k - 1], floor)) - std::log(std::max(sv[k], floor));
    if (gap > best) {
      best = gap;
      n = k;
    }
  }
  return n;
}

// A from Gamma_i = W1^-1 U1 S1^(1/2) by its shift invariance, Gamma_up A = Gamma_down (book,
// section 4.3.2, or PO-MOESP). `stabilise`: when A has a pole on or outside the unit circle,
// Maciejowski's step A = Gamma^+ [Gamma_down; 0] (J. M. Maciejowski, "Guaranteed stability with
// subspace methods", Systems & Control Letters 26, 1995), whose poles are strictly inside
// (Gamma A v = P J Gamma v with a projector P and the nilpotent shift J gives |lambda| < 1).
struct Poles {
  Poly den;
  double max_before = 0.0;
  bool stabilised = false;
};

Poles poles_from_gamma(const Projection& pr, int n, int i, bool stabilise) {
  const Eigen::MatrixXd gam = pr.w1inv_u.leftCols(n) * pr.sv.head(n).cwiseSqrt().asDiagonal();
  const auto cod = gam.topRows(i - 1).completeOrthogonalDecomposition();
  const Eigen::MatrixXd a = cod.solve(gam.bottomRows(i - 1));
  Poles out;
  auto z = eigenvalues(a);
  out.max_before = max_modulus(z);
  if (stabilise && !(out.max_before < 1.0)) {
    Eigen::MatrixXd shifted = Eigen::MatrixXd::Zero(i, n);
    shifted.topRows(i - 1) = gam.bottomRows(i - 1);
    const Eigen::MatrixXd as = gam.completeOrthogonalDecomposition().solve(shifted);
    z = eigenvalues(as);
    // Guaranteed in exact arithmetic; a pole left on the circle by rounding is reflected.
    for (auto& v : z) {
      if (!(std::abs(v) < 1.0)) v = 0.999 / std::conj(v);
    }
    out.stabilised = true;
  }
  out.den = poly_from_roots(z);
  return out;
}

// B (and D) and the initial state by linear least squares on the data, the poles fixed: for an
// observable (A, C) the outputs y = C (zI - A)^-1 B u + D u + C A^t x0 are exactly the span of
// z^-k / den u (k = s0..n, the numerator; s0 = 0 with D) and of the free responses
// z^-k / den delta (k = 0..n-1, the initial state), so the regression runs on scalar filters.
// This minimises the simulation error on the identification data for the given poles.
struct Numerator {
  Eigen::VectorXd b;
  double rss = 0.0;
  double condition = 1.0;
};

// out = x / den from rest (den monic): the first samples with bounds, the rest without.
void filter_inverse(const Poly& den, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  const Eigen::Index n = x.size(), na = den.size() - 1;
  out.resize(n);
  for (Eigen::Index t = 0; t < std::min(n, na); ++t) {
    double acc = x[t];
    for (Eigen::Index k = 1; k <= t; ++k) acc -= den[k] * out[t - k];
    out[t] = acc;
  }
  for (Eigen::Index t = na; t < n; ++t) {
    double acc = x[t];
    for (Eigen::Index k = 1; k <= na; ++k) acc -= den[k] * out[t - k];
    out[t] = acc;
  }
}

// Impulse response of 1/den, cut where it has decayed to nothing (for n consecutive samples
// below 1e-18 of its peak), so that the free-response columns cost their support only.
Eigen::VectorXd impulse_response(const Poly& den, Eigen::Index n_max) {
  const Eigen::Index na = den.size() - 1;
  Eigen::VectorXd g(n_max);
  double peak = 0.0;
  Eigen::Index small = 0;
  for (Eigen::Index t = 0; t < n_max; ++t) {
    double acc = t == 0 ? 1.0 : 0.0;
    for (Eigen::Index k = 1; k <= std::min(t, na); ++k) acc -= den[k] * g[t - k];
    g[t] = acc;
    peak = std::max(peak, std::abs(acc));
    small = std::abs(acc) < 1e-18 * peak ? small + 1 : 0;
    if (small > na && t > na) return g.head(t + 1);
    if (!std::isfinite(acc)) return g.head(t + 1);
  }
  return g;
}

// Regression columns of fit_numerator: uf delayed by s0 + k (k < nb), the impulse response g
// delayed by k (k < n), then y; zero where the shifted signal has no sample.
struct Columns {
  const Eigen::VectorXd& uf;
  const Eigen::VectorXd& g;
  const Eigen::VectorXd& y;
  int s0, nb, n;
  // Shift and signal of column c.
  void of(int c, const Eigen::VectorXd*& v, Eigen::Index& lag) const {
    if (c < nb) {
      v = &uf;
      lag = s0 + c;
    } else if (c < nb + n) {
      v = &g;
      lag = c - nb;
    } else {
      v = &y;
      lag = 0;
    }
  }
  // sum_t x(t - p) w(t - q) over t in [0, N) where both exist.
  double dot(int a, int b) const {
    const Eigen::VectorXd *x = nullptr, *w = nullptr;
    Eigen::Index p = 0, q = 0;
    of(a, x, p);
    of(b, w, q);
    const Eigen::Index nn = y.size();
    const Eigen::Index lo = std::max(p, q);
    const Eigen::Index hi = std::min({nn, p + x->size(), q + w->size()});
    if (hi <= lo) return 0.0;
    return x->segment(lo - p, hi - lo).dot(w->segment(lo - q, hi - lo));
  }
};

// B (and D) and the initial state by linear least squares on the data, the poles fixed: for an
// observable (A, C) the outputs y = C (zI - A)^-1 B u + D u + C A^t x0 are exactly the span of
// z^-k / den u (k = s0..n, the numerator; s0 = 0 with D) and of the free responses
// z^-k / den delta (k = 0..n-1, the initial state), so the regression runs on scalar filters.
// This minimises the simulation error on the identification data for the given poles.
// `accurate`: blocked QR of the regressor (the estimate); otherwise the normal equations from
// segment dot products (scoring the horizons: only the residual is needed, to a few digits).
Numerator fit_numerator(const Poly& den, const Eigen::VectorXd& u, const Eigen::VectorXd& y,
                        int n, bool feedthrough, bool accurate) {
  const int s0 = feedthrough ? 0 : 1;
  const int nb = n + 1 - s0;
  const int p = nb + n;
  const Eigen::Index nn = y.size();
  Eigen::VectorXd uf;
  filter_inverse(den, u, uf);
  const Eigen::VectorXd g = impulse_response(den, nn);
  const Columns cols{uf, g, y, s0, nb, n};
  Numerator out;
  if (!uf.allFinite() || !g.allFinite()) {
    out.b = Eigen::VectorXd::Zero(nb);
    out.rss = std::numeric_limits<double>::infinity();
    out.condition = std::numeric_limits<double>::infinity();
    return out;
  }
  if (!accurate) {
    Eigen::MatrixXd m(p + 1, p + 1);
    for (int a = 0; a <= p; ++a) {
      for (int b = 0; b <= a; ++b) m(a, b) = m(b, a) = cols.dot(a, b);
    }
    Eigen::LLT<Eigen::MatrixXd> llt(m.topLeftCorner(p, p));
    if (llt.info() == Eigen::Success) {
      const Eigen::VectorXd q = llt.matrixL().solve(m.col(p).head(p));
      out.b = llt.solve(m.col(p).head(p)).head(nb);
      out.rss = std::max(0.0, m(p, p) - q.squaredNorm());
      return out;
    }
  }
  const Eigen::MatrixXd rb = detail::tsqr_r(
      nn, p + 1, [&](Eigen::Index first, Eigen::Index rows, auto& blk) {
        for (int c = 0; c <= p; ++c) {
          const Eigen::VectorXd* v = nullptr;
          Eigen::Index lag = 0;
          cols.of(c, v, lag);
          // rows first..first+rows-1 of v delayed by lag, zero outside v's support
          const Eigen::Index lo = std::clamp<Eigen::Index>(lag - first, 0, rows);
          const Eigen::Index hi = std::clamp<Eigen::Index>(lag + v->size() - first, lo, rows);
          auto col = blk.col(c);
          col.head(lo).setZero();
          if (hi > lo) col.segment(lo, hi - lo) = v->segment(first + lo - lag, hi - lo);
          col.tail(rows - hi).setZero();
        }
      });
  const Eigen::MatrixXd r11 = rb.topLeftCorner(p, p);
  const Eigen::VectorXd bx = r11.triangularView<Eigen::Upper>().solve(rb.col(p).head(p));
  out.b = bx.head(nb);
  out.rss = rb(p, p) * rb(p, p);
  const Eigen::VectorXd d = r11.diagonal().cwiseAbs();
  out.condition = d.minCoeff() > 0 ? d.maxCoeff() / d.minCoeff()
                                   : std::numeric_limits<double>::infinity();
  return out;
}

// Everything one horizon gives.
struct Candidate {
  int horizon = 0;
  Poles poles;
  Numerator num;
  Eigen::VectorXd sv;
};

Candidate estimate_at(const Eigen::VectorXd& u, const Eigen::VectorXd& y, int i, int n,
                      const N4sidOptions& opt, const Lagged* g, bool accurate) {
  const Eigen::MatrixXd l = hankel_l(u, y, i, g);
  const Projection pr = project(l, i, opt.weighting);
  Candidate c;
  c.horizon = i;
  c.sv = pr.sv;
  if (!(pr.sv[n - 1] > 1e-13 * pr.sv[0])) {
    std::ostringstream os;
    os << "n4sid: order " << n << " is not supported by the data at horizon " << i
       << " (singular value " << pr.sv[n - 1] << " relative to " << pr.sv[0]
       << "); choose a lower order";
    throw ModelError(os.str());
  }
  c.poles = poles_from_gamma(pr, n, i, opt.stabilise);
  c.num = fit_numerator(c.poles.den, u, y, n, opt.feedthrough, accurate);
  return c;
}

Eigen::Index columns(Eigen::Index samples, int i) { return samples - 2 * i + 1; }

// Enough Hankel columns for a meaningful LQ: at least 4 i + 10 (more than the 4 i rows).
bool enough(Eigen::Index samples, int i) { return columns(samples, i) >= 4 * i + 10; }

}  // namespace

void N4sidOptions::validate() const {
  if (order < 0 || order > 50) {
    throw ConfigError("n4sid: order must be 0 (automatic) or 1..50, got " + std::to_string(order));
  }
  if (max_order < 1 || max_order > 50) {
    throw ConfigError("n4sid: max_order must be in 1..50, got " + std::to_string(max_order));
  }
  if (horizon < 0 || horizon > 500) {
    throw ConfigError("n4sid: horizon (block rows) must be 0 (automatic) or 2..500, got " +
                      std::to_string(horizon));
  }
  if (horizon > 0 && order > 0 && horizon <= order) {
    throw ConfigError("n4sid: horizon " + std::to_string(horizon) +
                      " block rows is too small for order " + std::to_string(order) +
                      " (the shift invariance of Gamma needs horizon > order; use --horizon " +
                      std::to_string(order + 1) + " or more, or 0 for automatic)");
  }
  if (horizon == 1) {
    throw ConfigError("n4sid: horizon 1 block row is too small (need horizon > order >= 1)");
  }
}

std::string to_string(SubspaceWeighting w) {
  switch (w) {
    case SubspaceWeighting::kN4sid: return "n4sid";
    case SubspaceWeighting::kMoesp: return "moesp";
    case SubspaceWeighting::kCva: return "cva";
  }
  return "?";
}

SubspaceWeighting weighting_from_string(const std::string& s) {
  if (s == "n4sid") return SubspaceWeighting::kN4sid;
  if (s == "moesp") return SubspaceWeighting::kMoesp;
  if (s == "cva") return SubspaceWeighting::kCva;
  throw ConfigError("n4sid weighting must be n4sid, moesp or cva, got '" + s + "'");
}

std::pair<Poly, Poly> ss_to_tf(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                               const Eigen::RowVectorXd& C) {
  // SISO identity det(zI - A + B C) = det(zI - A) (1 + C (zI - A)^-1 B), so the numerator of
  // C (zI - A)^-1 B is charpoly(A - B C) - charpoly(A).
  const Poly den = poly_from_roots(eigenvalues(A));
  const Poly num = poly_from_roots(eigenvalues(A - B * C)) - den;
  return {den, num};
}

Estimate n4sid(const Eigen::VectorXd& y, const Eigen::VectorXd& u_in, int nk,
               const N4sidOptions& opt) {
  opt.validate();
  const int s0 = opt.feedthrough ? 0 : 1;
  if (nk < s0) {
    throw ConfigError(opt.feedthrough
                          ? "n4sid: nk must be >= 0 with feedthrough, got " + std::to_string(nk)
                          : "n4sid: nk must be >= 1 (strictly proper model; --feedthrough "
                            "estimates D for nk = 0), got " + std::to_string(nk));
  }
  if (y.size() != u_in.size()) throw DataError("n4sid: y and u sizes differ");
  if (!y.allFinite() || !u_in.allFinite()) throw DataError("n4sid: the data are not finite");
  // Delays beyond the model's own (none with D, one without): shift the input.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(u_in.size());
  const Eigen::Index sh = nk - s0;
  if (sh < u.size()) u.tail(u.size() - sh) = u_in.head(u.size() - sh);
  const Eigen::Index nn = y.size();
  if (nn < 2 || (u.array() == u[0]).all()) {
    throw DataError("n4sid: the input is constant; identification needs an input that excites "
                    "the plant (a PRBS or multilevel signal)");
  }

  Estimate out;
  SubspaceInfo& info = out.subspace;
  info.weighting = to_string(opt.weighting);
  info.feedthrough = opt.feedthrough;

  // Order: given, or the largest gap of the singular values at a horizon of 2 max_order.
  int n = opt.order;
  if (n == 0) {
    int io = opt.horizon > 0 ? opt.horizon : std::max(2 * opt.max_order, opt.max_order + 2);
    while (io > 2 && !enough(nn, io)) --io;
    if (!enough(nn, io)) {
      throw DataError("n4sid: " + std::to_string(nn) + " samples are too few for any horizon");
    }
    const Lagged g = lagged(u, y, 2 * io, columns(nn, io));
    // The CVA singular values (canonical correlations between the past and the future outputs
    // with the future inputs removed) whatever the weighting: they are free of the units of y
    // and of the input spectrum, which scale the N4SID and MOESP ones (on the DC motor MOESP's
    // gap says order 1, the canonical correlations 2: docs/identification.md).
    const Projection pr = project(hankel_l(u, y, io, &g), io, SubspaceWeighting::kCva);
    n = order_from_gap(pr.sv, std::min(opt.max_order, io - 1));
    info.order_singular_values.assign(pr.sv.data(), pr.sv.data() + pr.sv.size());
    info.order_choice = "largest gap of the log canonical correlations (CVA singular values, "
                        "horizon " + std::to_string(io) + ", orders 1.." +
                        std::to_string(std::min(opt.max_order, io - 1)) + ")";
  } else {
    info.order_choice = "given";
  }
  info.order = n;

  // Persistent excitation: the input Hankel matrix [Uf; Up] must have full rank 2 i.
  auto check_excitation = [&](int i, const Lagged& g) {
    Eigen::MatrixXd uu(2 * i, 2 * i);
    for (int p = 0; p < 2 * i; ++p) {
      for (int q = 0; q < 2 * i; ++q) {
        int sp = 0, op = 0, sq = 0, oq = 0;
        row_of(p, i, sp, op);
        row_of(q, i, sq, oq);
        uu(p, q) = g.uu(op, oq);
      }
    }
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                   uu, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(ev[0] > 1e-12 * ev[ev.size() - 1])) {
      throw DataError("n4sid: the input is not persistently exciting of order " +
                      std::to_string(2 * i) + " (horizon " + std::to_string(i) +
                      " block rows): its Hankel matrix is singular; use a richer input (PRBS) or "
                      "a smaller --horizon");
    }
  };

  Candidate best;
  if (opt.horizon > 0) {
    const int i = opt.horizon;
    if (i <= n) {
      throw ConfigError("n4sid: horizon " + std::to_string(i) + " block rows is too small for order " +
                        std::to_string(n) + " (need horizon > order)");
    }
    if (!enough(nn, i)) {
      throw DataError("n4sid: " + std::to_string(nn) + " samples are too few for horizon " +
                      std::to_string(i) + " (need at least " + std::to_string(6 * i + 9) +
                      "); use a smaller --horizon or more data");
    }
    const Lagged g = lagged(u, y, 2 * i, columns(nn, i));
    check_excitation(i, g);
    best = estimate_at(u, y, i, n, opt, &g, true);
    info.horizon_choice = "given";
  } else {
    // Automatic horizon: every i = n+1 .. n+10 (Octave's default is min(2n, n+10)), scored by
    // the simulation error on the identification data (the output-error criterion, with the
    // initial state estimated, which fit_numerator minimises anyway). The order is fixed, so
    // the horizon is a nuisance parameter of the estimator, not a model complexity that the
    // in-sample error would overfit; the validation data stay untouched for the reported fit.
    // The singular-value gap is not used: it measures the order, not the model's fit.
    const int lo = n + 1;
    int hi = std::max(opt.max_horizon > 0 ? opt.max_horizon : n + 10, lo);
    while (hi > lo && !enough(nn, hi)) --hi;
    if (!enough(nn, lo)) {
      throw DataError("n4sid: " + std::to_string(nn) + " samples are too few for order " +
                      std::to_string(n) + " (horizon " + std::to_string(lo) + " needs at least " +
                      std::to_string(6 * lo + 9) + "); choose a lower order or give more data");
    }
    // One set of lagged products (with the column count of the largest horizon) serves every
    // candidate; hankel_l completes each Gram matrix to the candidate's own columns, so the
    // winner equals the model that a fixed --horizon gives (its numerator is refitted by QR).
    const Lagged g = lagged(u, y, 2 * hi, columns(nn, hi));
    check_excitation(lo, g);
    double best_rss = std::numeric_limits<double>::infinity();
    int best_i = lo;
    for (int i = lo; i <= hi; ++i) {
      Candidate c;
      try {
        c = estimate_at(u, y, i, n, opt, &g, false);
      } catch (const ModelError&) {
        continue;  // order not supported at this horizon
      }
      const double rss = std::isfinite(c.num.rss) ? c.num.rss
                                                  : std::numeric_limits<double>::infinity();
      info.horizon_scores.emplace_back(i, std::sqrt(rss / static_cast<double>(nn)));
      if (rss < best_rss) {
        best_rss = rss;
        best_i = i;
      }
    }
    if (info.horizon_scores.empty()) {
      throw ModelError("n4sid: order " + std::to_string(n) +
                       " is not supported by the data at any horizon; choose a lower order");
    }
    best = estimate_at(u, y, best_i, n, opt, &g, true);
    info.horizon_choice = "automatic: least simulation error on the identification data over " +
                          std::to_string(lo) + ".." + std::to_string(hi) + " block rows";
  }
  info.horizon = best.horizon;
  info.stabilised = best.poles.stabilised;
  info.max_pole_modulus_before = best.poles.max_before;

  out.a = best.poles.den;
  out.b = best.num.b;  // b0 acts s0 samples after the shifted input: nk in all
  out.c = Poly::Ones(1);
  out.nk = nk;
  out.singular_values.assign(best.sv.data(), best.sv.data() + best.sv.size());
  out.noise_variance = best.num.rss / static_cast<double>(nn);
  out.condition = best.num.condition;
  out.iterations = 0;
  if (info.stabilised) {
    std::ostringstream os;
    os << "n4sid: the subspace estimate of A had a pole of modulus " << info.max_pole_modulus_before
       << " (unstable); replaced by the stable A = Gamma^+ [Gamma_down; 0] (Maciejowski 1995)"
          ", B re-estimated";
    out.warnings.push_back(os.str());
  } else if (!controller::is_stable(out.a)) {
    out.warnings.push_back("n4sid: the identified A is not stable");
  }
  return out;
}

}  // namespace digitus::ident
