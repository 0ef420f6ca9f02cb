// N4SID subspace identification (Van Overschee & De Moor, Automatica 30(1), 1994; "Subspace
// Identification for Linear Systems", 1996, ch. 2 and 4), SISO, deterministic-stochastic.
#include <algorithm>
#include <cmath>
#include <complex>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"
#include "digitus/ident/methods.hpp"
#include "tsqr.hpp"

namespace digitus::ident {
namespace {

Poly charpoly(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  std::vector<std::complex<double>> c{1.0};
  if (n > 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::complex<double> z = es.eigenvalues()[k];
      std::vector<std::complex<double>> m(c.size() + 1, 0.0);
      for (std::size_t i = 0; i < c.size(); ++i) {
        m[i] += c[i];
        m[i + 1] -= z * c[i];
      }
      c = m;
    }
  }
  Poly p(static_cast<Eigen::Index>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) p[static_cast<Eigen::Index>(i)] = c[i].real();
  return p;
}

Eigen::MatrixXd pinv(const Eigen::MatrixXd& m, double rel_tol) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  const double tol = s.size() ? rel_tol * s[0] : 0.0;
  Eigen::VectorXd sinv(s.size());
  for (Eigen::Index k = 0; k < s.size(); ++k) sinv[k] = s[k] > tol ? 1.0 / s[k] : 0.0;
  return svd.matrixV() * sinv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

std::pair<Poly, Poly> ss_to_tf(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                               const Eigen::RowVectorXd& C) {
  // SISO identity det(zI - A + B C) = det(zI - A) (1 + C (zI - A)^-1 B), so the numerator of
  // C (zI - A)^-1 B is charpoly(A - B C) - charpoly(A).
  const Poly den = charpoly(A);
  const Poly num = charpoly(A - B * C) - den;
  return {den, num};
}

Estimate n4sid(const Eigen::VectorXd& y, const Eigen::VectorXd& u_in, int nk,
               const N4sidOptions& opt) {
  if (nk < 1) throw ConfigError("n4sid: nk must be >= 1 (strictly proper model), got " +
                                std::to_string(nk));
  if (y.size() != u_in.size()) throw DataError("n4sid: y and u sizes differ");
  if (opt.order < 0 || opt.max_order < 1 || opt.horizon < 0) {
    throw ConfigError("n4sid: order >= 0, max_order >= 1 and horizon >= 0 are required");
  }
  // Extra delays beyond the one of a strictly proper model: shift the input.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(u_in.size());
  const Eigen::Index sh = nk - 1;
  if (sh < u.size()) u.tail(u.size() - sh) = u_in.head(u.size() - sh);

  const int nmax = opt.order > 0 ? opt.order : opt.max_order;
  const int i = opt.horizon > 0 ? opt.horizon
                                : (opt.order > 0 ? std::max(2 * nmax, nmax + 2) : nmax + 2);
  if (i <= nmax) {
    throw ConfigError("n4sid: horizon " + std::to_string(i) + " must exceed the order " +
                      std::to_string(nmax));
  }
  const Eigen::Index j = y.size() - 2 * i + 1;
  if (j < 4 * i + 10) {
    throw DataError("n4sid: " + std::to_string(y.size()) + " samples are too few for horizon " +
                    std::to_string(i));
  }
  // H^T = [Uf Up Yp Yf]^T (block Hankel, one column per block row); H = L Q^T from the QR of
  // H^T, computed block-wise (only the small triangular factor is formed; no j x j products
  // and the Hankel matrix is never stored whole).
  const Eigen::MatrixXd rt = detail::tsqr_r(
      j, 4 * i, [&](Eigen::Index first, Eigen::Index rows, auto& blk) {
        for (int r = 0; r < i; ++r) {
          blk.col(r) = u.segment(first + i + r, rows);          // Uf
          blk.col(i + r) = u.segment(first + r, rows);          // Up
          blk.col(2 * i + r) = y.segment(first + r, rows);      // Yp
          blk.col(3 * i + r) = y.segment(first + i + r, rows);  // Yf
        }
      });
  const Eigen::MatrixXd l = rt.transpose();
  const Eigen::MatrixXd l21 = l.block(i, 0, 2 * i, i);
  const Eigen::MatrixXd l22 = l.block(i, i, 2 * i, 2 * i);
  const Eigen::MatrixXd l32 = l.block(3 * i, i, i, 2 * i);
  // Oblique projection O_i = Yf /_Uf Wp = L32 L22^+ Wp, with Wp = [L21 L22] [Q1; Q2]; Q has
  // orthonormal columns, so the SVD of O_i is that of the i x 3i matrix below.
  Eigen::MatrixXd wp(2 * i, 3 * i);
  wp << l21, l22;
  const Eigen::MatrixXd o = l32 * pinv(l22, 1e-12) * wp;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(o, Eigen::ComputeThinU);
  const Eigen::VectorXd sv = svd.singularValues();

  int n = opt.order;
  if (n == 0) {  // largest gap of log singular values among orders 1..max_order
    double best = -1.0;
    const double floor = std::max(sv[0], 1e-300) * 1e-15;
    for (int k = 1; k <= std::min<int>(opt.max_order, static_cast<int>(sv.size()) - 1); ++k) {
      const double gap = std::log(std::max(sv[k - 1], floor)) - std::log(std::max(sv[k], floor));
      if (gap > best) {
        best = gap;
        n = k;
      }
    }
  }
  if (!(sv[n - 1] > 1e-13 * sv[0])) {
    throw ModelError("n4sid: order " + std::to_string(n) +
                     " is not supported by the data (singular value " + std::to_string(sv[n - 1]) +
                     " relative to " + std::to_string(sv[0]) + "); choose a lower order");
  }
  // Extended observability matrix Gamma_i = U1 S1^(1/2); A from its shift invariance
  // (book, section 2.3.2 / algorithm 2).
  const Eigen::MatrixXd gam =
      svd.matrixU().leftCols(n) * sv.head(n).cwiseSqrt().asDiagonal();
  const Eigen::MatrixXd a =
      gam.topRows(i - 1).completeOrthogonalDecomposition().solve(gam.bottomRows(i - 1));
  // (C = Gamma's first row is not needed below: only the poles and the data fix B and x0.)

  // B and x0 by linear least squares on the data. For an observable (A, C) the outputs
  // y = C (zI - A)^-1 B u + C A^t x0 are, with D(z^-1) = det(I - A z^-1), exactly the span of
  // z^-k / D u (k = 1..n: the numerator b1..bn) and of the free responses 1/D delta(t - k)
  // (k = 0..n-1: the initial state), so the regression runs on scalar filters.
  const Poly den = charpoly(a);
  const Eigen::Index nn = y.size();
  const Eigen::VectorXd uf = controller::simulate(den, Poly::Ones(1), 1, u);  // z^-1/D u
  Eigen::MatrixXd freeresp(nn, n);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd imp = Eigen::VectorXd::Zero(nn);
    imp[k] = 1.0;
    freeresp.col(k) = controller::simulate(den, Poly::Ones(1), 0, imp);
  }
  const Eigen::MatrixXd rb = detail::tsqr_r(
      nn, 2 * n + 1, [&](Eigen::Index first, Eigen::Index rows, auto& blk) {
        for (int k = 0; k < n; ++k) {  // uf delayed by k more samples, zero before the start
          for (Eigen::Index r = 0; r < rows; ++r) {
            const Eigen::Index t = first + r - k;
            blk(r, k) = t >= 0 ? uf[t] : 0.0;
          }
        }
        blk.middleCols(n, n) = freeresp.middleRows(first, rows);
        blk.col(2 * n) = y.segment(first, rows);
      });
  const Eigen::MatrixXd r11 = rb.topLeftCorner(2 * n, 2 * n);
  const Eigen::VectorXd bx =
      r11.triangularView<Eigen::Upper>().solve(rb.col(2 * n).head(2 * n));

  Estimate out;
  out.a = den;
  out.b = bx.head(n);  // b1 z^-1 + ... + bn z^-n: nk = 1, plus the input shift
  out.c = Poly::Ones(1);
  out.nk = nk;
  out.singular_values.assign(sv.data(), sv.data() + sv.size());
  out.noise_variance = rb(2 * n, 2 * n) * rb(2 * n, 2 * n) / static_cast<double>(nn);
  out.condition = std::abs(r11(0, 0) / r11(2 * n - 1, 2 * n - 1));
  out.iterations = 0;
  if (!controller::is_stable(out.a)) {
    out.warnings.push_back("n4sid: the identified A is not stable");
  }
  return out;
}

}  // namespace digitus::ident
