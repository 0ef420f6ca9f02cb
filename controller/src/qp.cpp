#include "digitus/controller/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "digitus/common/error.hpp"

namespace digitus::controller {

DenseQp::DenseQp(const Eigen::MatrixXd& h, const Eigen::MatrixXd& a, int max_iterations)
    : h_(h), a_(a), max_iterations_(max_iterations) {
  const Eigen::Index n = h.rows();
  if (h.cols() != n || a.cols() != n) throw ModelError("DenseQp: H must be n x n and A m x n");
  Eigen::LLT<Eigen::MatrixXd> llt(h);
  if (llt.info() != Eigen::Success) throw ModelError("DenseQp: H is not positive definite");
  h_inv_ = llt.solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::Index m = a.rows();
  working_.resize(n);  // a linearly independent working set has at most n rows
  in_working_ = Eigen::VectorXi::Zero(m);
  hinv_at_.resize(n, n);
  s_.resize(n, n);
  q_.resize(n);
  p_.resize(n);
  mu_.resize(n);
  rhs_.resize(n);
  ax_.resize(m);
  ap_.resize(m);
  chol_.resize(n, n);
}

bool DenseQp::factor_working_set(int w) {
  // Cholesky-Banachiewicz on the leading w x w block; the relative pivot bound detects a
  // working set whose rows are (nearly) linearly dependent.
  double max_diag = 0.0;
  for (int i = 0; i < w; ++i) max_diag = std::max(max_diag, s_(i, i));
  for (int i = 0; i < w; ++i) {
    for (int j = 0; j <= i; ++j) {
      double v = s_(i, j);
      for (int k = 0; k < j; ++k) v -= chol_(i, k) * chol_(j, k);
      if (i == j) {
        if (!(v > 1e-10 * max_diag)) return false;
        chol_(i, i) = std::sqrt(v);
      } else {
        chol_(i, j) = v / chol_(j, j);
      }
    }
  }
  return true;
}

void DenseQp::solve_working_set(int w) {
  for (int i = 0; i < w; ++i) {  // L z = rhs
    double v = rhs_[i];
    for (int k = 0; k < i; ++k) v -= chol_(i, k) * mu_[k];
    mu_[i] = v / chol_(i, i);
  }
  for (int i = w - 1; i >= 0; --i) {  // L' mu = z
    double v = mu_[i];
    for (int k = i + 1; k < w; ++k) v -= chol_(k, i) * mu_[k];
    mu_[i] = v / chol_(i, i);
  }
}

void DenseQp::add_to_working_set(int i, int& w) {
  hinv_at_.col(w).noalias() = h_inv_ * a_.row(i).transpose();
  for (int k = 0; k <= w; ++k) {
    const double v = (k == w ? a_.row(i) : a_.row(working_[k])).dot(hinv_at_.col(w));
    s_(k, w) = v;
    s_(w, k) = v;
  }
  working_[w++] = i;
  in_working_[i] = 1;
}

void DenseQp::drop_from_working_set(int k, int& w) {
  in_working_[working_[k]] = 0;
  for (int j = k; j + 1 < w; ++j) {
    working_[j] = working_[j + 1];
    hinv_at_.col(j) = hinv_at_.col(j + 1);
  }
  for (int r = 0; r < w; ++r) {
    for (int c = k; c + 1 < w; ++c) s_(r, c) = s_(r, c + 1);
  }
  for (int r = k; r + 1 < w; ++r) {
    for (int c = 0; c + 1 < w; ++c) s_(r, c) = s_(r + 1, c);
  }
  --w;
}

QpResult DenseQp::solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                        const int* warm, int n_warm) {
  constexpr double kTol = 1e-10;
  const Eigen::Index n = h_.rows(), m = a_.rows();
  QpResult res;
  int w = 0;  // working-set size
  in_working_.setZero();
  // After a full, unblocked step x is the minimiser on the working set: p is zero in exact
  // arithmetic, and deciding that from a rounded |p| can stall, so it is taken as zero.
  bool at_minimum = false;
  for (int k = 0; k < n_warm && w < n; ++k) {
    const int i = warm[k];
    if (i < 0 || i >= m || in_working_[i]) continue;
    if (std::abs(a_.row(i).dot(x) - b[i]) > 1e-9 * (1.0 + std::abs(b[i]))) continue;
    add_to_working_set(i, w);
    // Keep the working set linearly independent: S must stay positive definite.
    if (!factor_working_set(w)) drop_from_working_set(w - 1, w);
  }
  for (res.iterations = 0; res.iterations < max_iterations_; ++res.iterations) {
    q_.noalias() = h_ * x;
    q_ += g;
    // Equality-constrained subproblem on the working set (range space):
    //   S mu = -A_W H^-1 q,  p = -H^-1 (q + A_W' mu),  S = A_W H^-1 A_W'.
    if (w == 0) {
      p_.noalias() = -h_inv_ * q_;
    } else {
      rhs_.head(w).noalias() = -hinv_at_.leftCols(w).transpose() * q_;
      // Independent by construction (blocking rows, warm check); a failure means rounding
      // or non-finite data: stop at the current iterate, which is feasible, and say so.
      if (!factor_working_set(w)) {
        res.factor_failed = true;
        break;
      }
      solve_working_set(w);
      p_.noalias() = -h_inv_ * q_;
      p_.noalias() -= hinv_at_.leftCols(w) * mu_.head(w);
    }
    if (at_minimum || w == n ||
        p_.lpNorm<Eigen::Infinity>() <= kTol * (1.0 + x.lpNorm<Eigen::Infinity>())) {
      at_minimum = false;
      // Stationary on the working set: optimal if every multiplier is non-negative.
      int drop = -1;
      double most_negative = -kTol;
      for (int k = 0; k < w; ++k) {
        if (mu_[k] < most_negative) {
          most_negative = mu_[k];
          drop = k;
        }
      }
      if (drop < 0) {
        res.converged = true;
        break;
      }
      drop_from_working_set(drop, w);
      continue;
    }
    // Longest feasible step along p, blocked by the first constraint it would cross.
    double step = 1.0;
    int blocking = -1;
    ax_.noalias() = a_ * x;
    ap_.noalias() = a_ * p_;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (in_working_[i]) continue;
      const double ap = ap_[i];
      if (ap > kTol) {
        const double t = (b[i] - ax_[i]) / ap;
        if (t < step) {
          step = t < 0.0 ? 0.0 : t;
          blocking = static_cast<int>(i);
        }
      }
    }
    x += step * p_;
    at_minimum = blocking < 0;
    if (blocking >= 0 && w < n) add_to_working_set(blocking, w);
  }
  res.active = w;
  return res;
}

}  // namespace digitus::controller
