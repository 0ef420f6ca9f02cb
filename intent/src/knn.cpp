#include "digitus/intent/knn.hpp"

#include <algorithm>
#include <limits>

#include "digitus/common/error.hpp"

namespace digitus::intent {

void Knn::allocate_scratch() {
  const int k = std::min<int>(p_.k, static_cast<int>(x_.cols()));
  best_d_.resize(k);
  best_i_.resize(k);
}

void Knn::train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) {
  if (p_.k < 1) throw ConfigError("knn.k must be >= 1, got " + std::to_string(p_.k));
  check_training_set(x, y, n_classes);
  x_ = x.transpose();
  y_ = y;
  allocate_scratch();
}

int Knn::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                 Eigen::Ref<Eigen::VectorXd> scores) const noexcept {
  const Eigen::Index k = best_d_.size();
  best_d_.setConstant(std::numeric_limits<double>::infinity());
  best_i_.setConstant(-1);
  for (Eigen::Index j = 0; j < x_.cols(); ++j) {
    const double d = (x_.col(j) - x).squaredNorm();
    if (!(d < best_d_[k - 1])) continue;  // keeps the earlier sample on equal distance
    Eigen::Index pos = k - 1;
    while (pos > 0 && d < best_d_[pos - 1]) {
      best_d_[pos] = best_d_[pos - 1];
      best_i_[pos] = best_i_[pos - 1];
      --pos;
    }
    best_d_[pos] = d;
    best_i_[pos] = static_cast<int>(j);
  }
  scores.setZero();
  for (Eigen::Index r = 0; r < k; ++r) {
    if (best_i_[r] >= 0) scores[y_[best_i_[r]]] += 1.0;
  }
  // Ties: the tied class whose member comes first in distance order.
  const double top = scores.maxCoeff();
  int best = 0;
  for (Eigen::Index r = 0; r < k; ++r) {
    if (best_i_[r] >= 0 && scores[y_[best_i_[r]]] == top) {
      best = y_[best_i_[r]];
      break;
    }
  }
  scores /= static_cast<double>(k);
  return best;
}

nlohmann::json Knn::to_json() const {
  return {{"type", type()},
          {"k", p_.k},
          {"classes", n_classes_},
          {"features", n_features_},
          {"samples", x_.cols()},
          {"x", matrix_to_json(x_.transpose())},
          {"y", std::vector<int>(y_.data(), y_.data() + y_.size())}};
}

void Knn::from_json(const nlohmann::json& j, const std::string& where) {
  p_.k = require(j, "k", where).get<int>();
  if (p_.k < 1) throw ModelError(where + ": knn k must be >= 1");
  n_classes_ = require(j, "classes", where).get<int>();
  n_features_ = require(j, "features", where).get<int>();
  const auto n = require(j, "samples", where).get<Eigen::Index>();
  x_ = matrix_from_json(require(j, "x", where), n, n_features_, where + ": x").transpose();
  const auto y = require(j, "y", where).get<std::vector<int>>();
  if (static_cast<Eigen::Index>(y.size()) != n)
    throw ModelError(where + ": knn y has wrong length");
  y_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (y[static_cast<std::size_t>(i)] < 0 || y[static_cast<std::size_t>(i)] >= n_classes_) {
      throw ModelError(where + ": knn y[" + std::to_string(i) + "] is not a class index");
    }
    y_[i] = y[static_cast<std::size_t>(i)];
  }
  allocate_scratch();
}

}  // namespace digitus::intent
