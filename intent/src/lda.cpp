#include "digitus/intent/lda.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "digitus/common/error.hpp"

namespace digitus::intent {

void Lda::train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) {
  if (!(p_.shrinkage >= 0.0 && p_.shrinkage <= 1.0)) {
    throw ConfigError("lda.shrinkage must be in [0, 1], got " + std::to_string(p_.shrinkage));
  }
  check_training_set(x, y, n_classes);
  const Eigen::Index n = x.rows(), p = x.cols();
  const int k = n_classes;
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(k, p);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(k);
  for (Eigen::Index i = 0; i < n; ++i) {
    means.row(y[i]) += x.row(i);
    count[y[i]] += 1.0;
  }
  for (int c = 0; c < k; ++c) {
    if (count[c] == 0.0) {
      throw DataError("lda: class index " + std::to_string(c) + " has no training sample");
    }
    means.row(c) /= count[c];
  }
  if (n <= k) throw DataError("lda: need more samples than classes");
  // Pooled within-class covariance, unbiased: sum_k sum_{i in k} (x_i - m_k)(x_i - m_k)' / (n - K).
  Eigen::MatrixXd centred(n, p);
  for (Eigen::Index i = 0; i < n; ++i) centred.row(i) = x.row(i) - means.row(y[i]);
  Eigen::MatrixXd s = (centred.transpose() * centred) / static_cast<double>(n - k);
  const double mu = s.trace() / static_cast<double>(p);
  s = (1.0 - p_.shrinkage) * s;
  s.diagonal().array() += p_.shrinkage * mu;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
  if (ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().minCoeff() > 1e-12 * std::max(mu, 1e-300))) {
    throw DataError(
        "lda: the pooled covariance is singular (constant or collinear features); use "
        "shrinkage > 0");
  }
  w_ = ldlt.solve(means.transpose()).transpose();  // K x p
  b_.resize(k);
  for (int c = 0; c < k; ++c) {
    b_[c] = -0.5 * w_.row(c).dot(means.row(c)) + std::log(count[c] / static_cast<double>(n));
  }
}

int Lda::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                 Eigen::Ref<Eigen::VectorXd> scores) const noexcept {
  scores.noalias() = w_ * x;
  scores += b_;
  softmax_inplace(scores);
  return argmax(scores);
}

nlohmann::json Lda::to_json() const {
  return {{"type", type()},          {"shrinkage", p_.shrinkage},     {"classes", n_classes_},
          {"features", n_features_}, {"weights", matrix_to_json(w_)}, {"bias", matrix_to_json(b_)}};
}

void Lda::from_json(const nlohmann::json& j, const std::string& where) {
  p_.shrinkage = require(j, "shrinkage", where).get<double>();
  n_classes_ = require(j, "classes", where).get<int>();
  n_features_ = require(j, "features", where).get<int>();
  w_ = matrix_from_json(require(j, "weights", where), n_classes_, n_features_, where + ": weights");
  b_ = matrix_from_json(require(j, "bias", where), n_classes_, 1, where + ": bias");
}

}  // namespace digitus::intent
