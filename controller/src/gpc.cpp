#include "digitus/controller/gpc.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "digitus/common/error.hpp"

namespace digitus::controller {
namespace {

void require(bool ok, const std::string& msg) {
  if (!ok) throw ConfigError("GPC parameter " + msg);
}

}  // namespace

void GpcParams::validate() const {
  require(n1 >= 1, "n1 must be >= 1, got " + std::to_string(n1));
  require(n2 >= n1, "n2 must be >= n1, got " + std::to_string(n2));
  require(n2 <= 1000, "n2 must be <= 1000, got " + std::to_string(n2));
  require(nu >= 1 && nu <= n2, "nu must be in 1..n2, got " + std::to_string(nu));
  require(std::isfinite(alpha) && alpha > 0, "alpha must be > 0, got " + std::to_string(alpha));
  require(std::isfinite(lambda) && lambda >= 0,
          "lambda must be >= 0, got " + std::to_string(lambda));
  require(preview >= 0, "preview must be >= 0, got " + std::to_string(preview));
  require(std::isfinite(u_min) && std::isfinite(u_max) && u_min < u_max,
          "u_min < u_max (finite) required, got " + std::to_string(u_min) + ", " +
              std::to_string(u_max));
  require(du_max > 0, "du_max must be > 0, got " + std::to_string(du_max));
  require(qp_max_iterations >= 1, "qp_max_iterations must be >= 1");
  require(std::isfinite(quantization) && quantization >= 0,
          "quantization must be >= 0 (0: off), got " + std::to_string(quantization));
}

Gpc::Gpc(const CarimaModel& model, const GpcParams& params) : model_(model), params_(params) {
  params_.validate();
  model_.validate(false);
  const Poly ap = model_.position_a();
  at_ = conv(ap, delta());
  t_ = model_.c;
  const Poly& b = model_.b;
  const int na = static_cast<int>(at_.size()) - 1;
  const int nb = static_cast<int>(b.size());
  const int nt = static_cast<int>(t_.size()) - 1;
  const int nk = model_.nk;
  ny_ = std::max({na, nt, 1});
  nd_ = std::max({nk + nb - 2, nt, 0});
  const int n2 = params_.n2, n1 = params_.n1, nu = params_.nu;
  const int rows = n2 - n1 + 1;

  // Step response s_i of z^-nk B / A_pos: the effect on y(t+i) of du(t) = 1.
  const Eigen::VectorXd s = step_response(ap, b, nk, n2 + 1);
  g_ = Eigen::MatrixXd::Zero(rows, nu);
  for (int r = 0; r < rows; ++r) {
    const int i = n1 + r;
    for (int j = 0; j < nu && j <= i; ++j) g_(r, j) = s[i - j];
  }
  if (g_.norm() == 0.0) {
    throw ModelError("GPC: the step response is zero over the horizon (nk " + std::to_string(nk) +
                     " > n2 " + std::to_string(n2) + "?)");
  }

  // Free-response map F, column by column: the free response is linear in the past data, so
  // F e_k is the prediction from a unit value in past slot k with all future du = 0.
  // Filtered model: A~ y_f(t) = B du_f(t - nk); future du_f from du_f = du / T with du = 0;
  // output y = T y_f (Clarke & Mohtadi 1989, the T-filter as an observer polynomial).
  const int np = ny_ + nd_;
  f_ = Eigen::MatrixXd::Zero(rows, np);
  std::vector<double> yf(ny_ + n2 + 1), duf(nd_ + n2 + 1);
  for (int col = 0; col < np; ++col) {
    std::fill(yf.begin(), yf.end(), 0.0);
    std::fill(duf.begin(), duf.end(), 0.0);
    // yf[ny_ - 1 - k] = y_f(t - k); duf[nd_ - 1 - k] = du_f(t - 1 - k)
    if (col < ny_) {
      yf[ny_ - 1 - col] = 1.0;
    } else {
      duf[nd_ - 1 - (col - ny_)] = 1.0;
    }
    auto yf_at = [&](int tau) -> double& { return yf[ny_ - 1 + tau]; };    // tau = 0 is t
    auto duf_at = [&](int tau) -> double& { return duf[nd_ + tau]; };     // tau = 0 is t
    for (int tau = 0; tau < n2; ++tau) {  // future du_f(t + tau) from the filter memory
      double v = 0.0;
      for (int i = 1; i <= nt; ++i) v -= t_[i] * duf_at(tau - i);
      duf_at(tau) = v;
    }
    for (int j = 1; j <= n2; ++j) {
      double v = 0.0;
      for (int i = 1; i <= na; ++i) v -= at_[i] * yf_at(j - i);
      for (int l = 0; l < nb; ++l) v += b[l] * duf_at(j - nk - l);
      yf_at(j) = v;
    }
    for (int r = 0; r < rows; ++r) {
      const int j = n1 + r;
      double v = 0.0;
      for (int i = 0; i <= nt; ++i) v += t_[i] * yf_at(j - i);
      f_(r, col) = v;
    }
  }

  // Unconstrained gain (first row of the least-squares solution).
  const Eigen::MatrixXd hess = params_.alpha * g_.transpose() * g_ +
                               params_.lambda * Eigen::MatrixXd::Identity(nu, nu);
  const Eigen::MatrixXd m = hess.ldlt().solve(params_.alpha * g_.transpose());
  k_ = m.row(0);
  kf_ = k_ * f_;
  // A model whose numbers overflow the design (e.g. B = 1e300) would make every step
  // non-finite: refused here, at design time, naming what diverged.
  if (!g_.allFinite() || !f_.allFinite() || !k_.allFinite() || !kf_.allFinite())
    throw ModelError(std::string("GPC design: the model gives a non-finite ") +
                     (!g_.allFinite() ? "step-response matrix G"
                                      : (!f_.allFinite() ? "free-response map F" : "gain K")) +
                     "; its A/B coefficients are out of any usable range");
  past_ = Eigen::VectorXd::Zero(np);
  w_ = Eigen::VectorXd::Zero(rows);
  qa_ = ap;
  qb_ = b;
  ye_hist_ = Eigen::VectorXd::Zero(std::max<Eigen::Index>(ap.size() - 1, 1));
  u_hist_ = Eigen::VectorXd::Zero(nk + nb - 1);

  if (params_.constrained) {
    // Variables x = du(t..t+Nu-1). u(t+j) = u_prev + sum_{l<=j} x_l.
    // Rows: [L; -L; I; -I] x <= [u_max - u_prev; u_prev - u_min; du_max; du_max].
    const bool rate = std::isfinite(params_.du_max);
    const int mrows = rate ? 4 * nu : 2 * nu;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(mrows, nu);
    for (int j = 0; j < nu; ++j) {
      for (int l = 0; l <= j; ++l) {
        a(j, l) = 1.0;
        a(nu + j, l) = -1.0;
      }
      if (rate) {
        a(2 * nu + j, j) = 1.0;
        a(3 * nu + j, j) = -1.0;
      }
    }
    qp_ = std::make_unique<DenseQp>(hess, a, params_.qp_max_iterations);
    qp_g_ = params_.alpha * g_.transpose();
    f_now_.resize(rows);
    e_.resize(rows);
    qp_lin_.resize(nu);
    qp_b_.resize(mrows);
    x_ = Eigen::VectorXd::Zero(nu);
    warm_ = Eigen::VectorXi::Zero(nu);
  }
}

void Gpc::reset(double y, double u) {
  // At rest: all past outputs equal y and all past increments are zero. Filtered by 1/T, a
  // constant y stays y / T(1) (T monic and stable, so T(1) > 0).
  const double yf = y / t_.sum();
  past_.head(ny_).setConstant(yf);
  past_.tail(nd_).setZero();
  u_prev_ = u;
  u_before_ = u;
  last_filter_mem_ = 0.0;
  if (qp_) x_.setZero();
  n_warm_ = 0;
  pred_valid_ = false;
  y_used_ = y;
  ye_hist_.setConstant(y);
  u_hist_.setConstant(u);
}

void Gpc::predict_next() {
  // yhat(t+1) = -sum_{i>=1} a_i y_est(t+1-i) + sum_l b_l u(t+1-nk-l)
  double v = 0.0;
  for (Eigen::Index i = 1; i < qa_.size(); ++i) v -= qa_[i] * ye_hist_[i - 1];
  for (Eigen::Index l = 0; l < qb_.size(); ++l) v += qb_[l] * u_hist_[model_.nk - 1 + l];
  pred_next_ = v;
  pred_valid_ = std::isfinite(v);
}

void Gpc::push_output(double y) {
  // y_f(t) = y(t) - sum t_i y_f(t-i); then shift the output history.
  double yf = y;
  const int nt = static_cast<int>(t_.size()) - 1;
  for (int i = 1; i <= nt; ++i) yf -= t_[i] * past_[i - 1];
  for (int k = ny_ - 1; k > 0; --k) past_[k] = past_[k - 1];
  past_[0] = yf;
}

void Gpc::push_increment(double du) {
  if (nd_ == 0) return;
  double mem = 0.0;  // du_f(t) = du(t) - sum t_i du_f(t-i)
  const int nt = static_cast<int>(t_.size()) - 1;
  for (int i = 1; i <= nt; ++i) mem -= t_[i] * past_[ny_ + i - 1];
  for (int k = nd_ - 1; k > 0; --k) past_[ny_ + k] = past_[ny_ + k - 1];
  past_[ny_] = du + mem;
  last_filter_mem_ = mem;
}

void Gpc::fill_reference(const double* window, int n) {
  // w(t+i) for i = N1..N2: from the window up to the preview length, then hold the last.
  const int last = std::min(n - 1, params_.preview);
  for (int r = 0; r < w_.size(); ++r) {
    const int i = params_.n1 + r;
    w_[r] = window[std::min(i, last)];
  }
}

StepStatus Gpc::step(double y, const double* window, int n, double& u) {
  if (!std::isfinite(y) || window == nullptr || n < 1) {
    u = u_prev_;
    pred_valid_ = false;
    return StepStatus::kInvalidInput;
  }
  const int last = std::min(n - 1, params_.preview);
  for (int i = 0; i <= last; ++i) {
    if (!std::isfinite(window[i])) {
      u = u_prev_;
      pred_valid_ = false;
      return StepStatus::kInvalidInput;
    }
  }
  // Quantization-aware estimate: the prediction, projected onto the reading's cell.
  y_used_ = y;
  if (params_.quantization > 0.0 && pred_valid_) {
    const double h = 0.5 * params_.quantization;
    y_used_ = std::clamp(pred_next_, y - h, y + h);
  }
  push_output(y_used_);
  if (params_.quantization > 0.0) {
    for (Eigen::Index k = ye_hist_.size() - 1; k > 0; --k) ye_hist_[k] = ye_hist_[k - 1];
    ye_hist_[0] = y_used_;
  }
  fill_reference(window, n);
  StepStatus status = StepStatus::kOk;
  double du = 0.0;
  if (!qp_) {
    du = k_.dot(w_) - kf_.dot(past_);
    const double unclipped = u_prev_ + du;
    if (!std::isfinite(unclipped)) return diverged(y, u_prev_, u);  // never clip an overflow
    const double clipped = std::clamp(unclipped, params_.u_min, params_.u_max);
    if (clipped != unclipped) status = StepStatus::kSaturated;
    du = clipped - u_prev_;
  } else {
    // QP: minimise 1/2 x'Hx + x'(alpha G'(f - w)), H = alpha G'G + lambda I.
    f_now_.noalias() = f_ * past_;
    e_ = f_now_ - w_;
    qp_lin_.noalias() = qp_g_ * e_;
    const int nu = params_.nu;
    const double umax = std::max(params_.u_max - u_prev_, 0.0);
    const double umin = std::max(u_prev_ - params_.u_min, 0.0);
    qp_b_.segment(0, nu).setConstant(umax);
    qp_b_.segment(nu, nu).setConstant(umin);
    if (qp_b_.size() > 2 * nu) qp_b_.tail(2 * nu).setConstant(params_.du_max);
    // Warm start: the previous solution shifted by one sample, if it is still feasible;
    // otherwise x = 0 (keep the previous input), which always is.
    for (int j = 0; j + 1 < nu; ++j) x_[j] = x_[j + 1];
    x_[nu - 1] = 0.0;
    double cum = 0.0;
    bool feasible = true;
    for (int j = 0; j < nu && feasible; ++j) {
      cum += x_[j];
      feasible = cum <= umax && -cum <= umin && std::abs(x_[j]) <= params_.du_max;
    }
    if (!feasible) {
      x_.setZero();
      n_warm_ = 0;
    }
    const QpResult r = qp_->solve(qp_lin_, qp_b_, x_, warm_.data(), n_warm_);
    // The next step's warm working set: each constraint moves one sample earlier; those on
    // the sample just applied (index 0 of each group) fall out.
    n_warm_ = 0;
    for (int k = 0; k < r.active; ++k) {
      const int c = qp_->working_set()[k];
      if (c % nu != 0) warm_[n_warm_++] = c - 1;
    }
    // The solution meets the limits up to rounding; clamp so the output meets them exactly.
    du = std::clamp(x_[0], -params_.du_max, params_.du_max);
    du = std::clamp(u_prev_ + du, params_.u_min, params_.u_max) - u_prev_;
    if (r.factor_failed) {
      status = StepStatus::kQpFailed;
    } else if (!r.converged) {
      status = StepStatus::kQpIterLimit;
    } else if (r.active > 0) {
      status = StepStatus::kConstrained;
    }
  }
  // Containment: a non-finite increment (a diverged law, a NaN that reached the memory)
  // neither leaves nor stays: hold the last output and restart at rest at (y, that output).
  if (!std::isfinite(du) || !std::isfinite(u_prev_ + du)) return diverged(y, u_prev_, u);
  u_before_ = u_prev_;
  u_prev_ += du;
  push_increment(du);
  if (params_.quantization > 0.0) {
    for (Eigen::Index k = u_hist_.size() - 1; k > 0; --k) u_hist_[k] = u_hist_[k - 1];
    u_hist_[0] = u_prev_;
    predict_next();
  }
  if (!past_.allFinite()) return diverged(y, u_before_, u);
  u = u_prev_;
  return status;
}

StepStatus Gpc::diverged(double y, double last, double& u) {
  const double hold =
      std::isfinite(last) && last >= params_.u_min && last <= params_.u_max ? last : 0.0;
  reset(std::isfinite(y) ? y : 0.0, hold);
  ++diverged_;
  u = hold;
  return StepStatus::kDiverged;
}

void Gpc::set_applied_input(double u_applied) {
  if (!std::isfinite(u_applied)) return;
  // Replace the last increment du(t) by the one actually applied; the filter memory part of
  // du_f(t) is unchanged.
  if (nd_ > 0) past_[ny_] = (u_applied - u_before_) + last_filter_mem_;
  u_prev_ = u_applied;
  if (params_.quantization > 0.0) {
    u_hist_[0] = u_applied;
    predict_next();
  }
}

Eigen::VectorXd Gpc::free_response() const { return f_ * past_; }

}  // namespace digitus::controller
