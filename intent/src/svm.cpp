#include "digitus/intent/svm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "digitus/common/error.hpp"

namespace digitus::intent {
namespace {

// Dual of one binary soft-margin SVM (Fan, Chen & Lin 2005, eq. 1):
//   min 0.5 a'Qa - e'a,  0 <= a_i <= C,  y'a = 0,  Q_ij = y_i y_j K_ij,
// solved by SMO with the maximal violating pair (WSS1). Returns alpha and rho, with the
// decision function f(x) = sum_i a_i y_i K(x_i, x) - rho.
struct BinarySolution {
  Eigen::VectorXd alpha;
  double rho = 0.0;
  int iterations = 0;
};

BinarySolution solve_binary(const Eigen::MatrixXf& k, const Eigen::VectorXd& y, double c,
                            double tol, int max_iter) {
  const Eigen::Index n = y.size();
  BinarySolution s;
  s.alpha = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd g = -Eigen::VectorXd::Ones(n);  // gradient Q a - e
  auto& a = s.alpha;
  constexpr double kTau = 1e-12;
  double m_up = 0, m_low = 0;
  for (int it = 0; it < max_iter; ++it) {
    // i in I_up maximises -y G; j in I_low minimises -y G.
    Eigen::Index i = -1, j = -1;
    double gmax = -std::numeric_limits<double>::infinity();
    double gmin = std::numeric_limits<double>::infinity();
    for (Eigen::Index t = 0; t < n; ++t) {
      const double v = -y[t] * g[t];
      const bool up = (y[t] > 0 && a[t] < c) || (y[t] < 0 && a[t] > 0);
      const bool low = (y[t] < 0 && a[t] < c) || (y[t] > 0 && a[t] > 0);
      if (up && v > gmax) {
        gmax = v;
        i = t;
      }
      if (low && v < gmin) {
        gmin = v;
        j = t;
      }
    }
    m_up = gmax;
    m_low = gmin;
    s.iterations = it;
    if (i < 0 || j < 0 || gmax - gmin < tol) break;
    double quad = static_cast<double>(k(i, i)) + k(j, j) - 2.0 * k(i, j);
    if (quad <= 0.0) quad = kTau;
    // Move a_i += y_i t, a_j -= y_j t along the feasible direction; clip to the box.
    double t = (gmax - gmin) / quad;
    t = std::min(t, y[i] > 0 ? c - a[i] : a[i]);
    t = std::min(t, y[j] > 0 ? a[j] : c - a[j]);
    const double dai = y[i] * t, daj = -y[j] * t;
    a[i] += dai;
    a[j] += daj;
    a[i] = std::clamp(a[i], 0.0, c);
    a[j] = std::clamp(a[j], 0.0, c);
    for (Eigen::Index r = 0; r < n; ++r) {
      g[r] += y[r] * (y[i] * k(r, i) * dai + y[j] * k(r, j) * daj);
    }
  }
  // rho = y_t G_t on free vectors (KKT), else the middle of the violating interval.
  double sum = 0.0;
  int free = 0;
  for (Eigen::Index t = 0; t < n; ++t) {
    if (a[t] > 0.0 && a[t] < c) {
      sum += y[t] * g[t];
      ++free;
    }
  }
  s.rho = free > 0 ? sum / free : -(m_up + m_low) / 2.0;
  return s;
}

}  // namespace

void Svm::train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) {
  check_training_set(x, y, n_classes);
  if (!(p_.c > 0.0)) throw ConfigError("svm.c must be > 0, got " + std::to_string(p_.c));
  if (!(p_.gamma >= 0.0)) throw ConfigError("svm.gamma must be >= 0 (0 = 1/features)");
  const Eigen::Index n = x.rows();
  if (n > p_.max_training_rows) {
    throw DataError("svm: " + std::to_string(n) + " training windows exceed the limit of " +
                    std::to_string(p_.max_training_rows) + " (the Gram matrix is held in memory)");
  }
  gamma_ = p_.gamma > 0.0 ? p_.gamma : 1.0 / static_cast<double>(x.cols());
  Eigen::MatrixXf k(n, n);
  if (p_.kernel == SvmKernel::kLinear) {
    k = (x * x.transpose()).cast<float>();
  } else {
    const Eigen::VectorXd sq = x.rowwise().squaredNorm();
    const Eigen::MatrixXd dot = x * x.transpose();
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        k(i, j) =
            static_cast<float>(std::exp(-gamma_ * std::max(0.0, sq[i] + sq[j] - 2 * dot(i, j))));
      }
    }
  }
  const int kc = n_classes;
  Eigen::MatrixXd ay = Eigen::MatrixXd::Zero(n, kc);  // a_i y_i per machine
  bias_.resize(kc);
  for (int c = 0; c < kc; ++c) {
    Eigen::VectorXd yc(n);
    for (Eigen::Index i = 0; i < n; ++i) yc[i] = y[i] == c ? 1.0 : -1.0;
    const auto sol = solve_binary(k, yc, p_.c, p_.tolerance, p_.max_iterations);
    ay.col(c) = sol.alpha.cwiseProduct(yc);
    bias_[c] = -sol.rho;
  }
  if (p_.kernel == SvmKernel::kLinear) {
    coef_ = ay.transpose() * x;  // K x p: w_k = sum_i a_i y_i x_i
    sv_.resize(0, 0);
  } else {
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (ay.row(i).cwiseAbs().maxCoeff() > 0.0) keep.push_back(i);
    }
    sv_.resize(static_cast<Eigen::Index>(keep.size()), x.cols());
    coef_.resize(static_cast<Eigen::Index>(keep.size()), kc);
    for (std::size_t r = 0; r < keep.size(); ++r) {
      sv_.row(static_cast<Eigen::Index>(r)) = x.row(keep[r]);
      coef_.row(static_cast<Eigen::Index>(r)) = ay.row(keep[r]);
    }
  }
  kbuf_.resize(sv_.rows());
}

void Svm::decision_values(const Eigen::Ref<const Eigen::VectorXd>& x,
                          Eigen::Ref<Eigen::VectorXd> f) const noexcept {
  if (p_.kernel == SvmKernel::kLinear) {
    f.noalias() = coef_ * x;
  } else {
    for (Eigen::Index i = 0; i < sv_.rows(); ++i) {
      kbuf_[i] = std::exp(-gamma_ * (sv_.row(i).transpose() - x).squaredNorm());
    }
    f.noalias() = coef_.transpose() * kbuf_;
  }
  f += bias_;
}

int Svm::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                 Eigen::Ref<Eigen::VectorXd> scores) const noexcept {
  decision_values(x, scores);
  const int best = argmax(scores);
  softmax_inplace(scores);
  return best;
}

nlohmann::json Svm::to_json() const {
  nlohmann::json j = {{"type", type()},
                      {"kernel", p_.kernel == SvmKernel::kLinear ? "linear" : "rbf"},
                      {"c", p_.c},
                      {"gamma", gamma_},
                      {"classes", n_classes_},
                      {"features", n_features_},
                      {"bias", matrix_to_json(bias_)},
                      {"coef_rows", coef_.rows()},
                      {"coef", matrix_to_json(coef_)}};
  if (p_.kernel == SvmKernel::kRbf) j["support_vectors"] = matrix_to_json(sv_);
  return j;
}

void Svm::from_json(const nlohmann::json& j, const std::string& where) {
  const auto kernel = require(j, "kernel", where).get<std::string>();
  if (kernel != "linear" && kernel != "rbf") {
    throw ModelError(where + ": svm kernel must be \"linear\" or \"rbf\", got \"" + kernel + "\"");
  }
  p_.kernel = kernel == "linear" ? SvmKernel::kLinear : SvmKernel::kRbf;
  p_.c = require(j, "c", where).get<double>();
  gamma_ = require(j, "gamma", where).get<double>();
  n_classes_ = require(j, "classes", where).get<int>();
  n_features_ = require(j, "features", where).get<int>();
  bias_ = matrix_from_json(require(j, "bias", where), n_classes_, 1, where + ": bias");
  const auto rows = require(j, "coef_rows", where).get<Eigen::Index>();
  if (p_.kernel == SvmKernel::kLinear) {
    coef_ = matrix_from_json(require(j, "coef", where), n_classes_, n_features_, where + ": coef");
    sv_.resize(0, 0);
  } else {
    coef_ = matrix_from_json(require(j, "coef", where), rows, n_classes_, where + ": coef");
    sv_ = matrix_from_json(require(j, "support_vectors", where), rows, n_features_,
                           where + ": support_vectors");
  }
  kbuf_.resize(sv_.rows());
}

}  // namespace digitus::intent
