#include "digitus/intent/classifier.hpp"

#include <cmath>

#include "digitus/common/error.hpp"
#include "digitus/intent/knn.hpp"
#include "digitus/intent/lda.hpp"
#include "digitus/intent/mlp.hpp"
#include "digitus/intent/random_forest.hpp"
#include "digitus/intent/svm.hpp"

namespace digitus::intent {

void Classifier::check_training_set(const Eigen::MatrixXd& x, const Eigen::VectorXi& y,
                                    int n_classes) {
  if (x.rows() == 0 || x.cols() == 0) throw DataError(type() + ": empty training set");
  if (x.rows() != y.size()) {
    throw DataError(type() + ": " + std::to_string(x.rows()) + " feature rows but " +
                    std::to_string(y.size()) + " labels");
  }
  if (n_classes < 2) throw DataError(type() + ": need at least 2 classes");
  if (!x.allFinite()) throw DataError(type() + ": training features contain NaN or Inf");
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y[i] < 0 || y[i] >= n_classes) {
      throw DataError(type() + ": class index " + std::to_string(y[i]) + " at row " +
                      std::to_string(i) + " outside [0, " + std::to_string(n_classes) + ")");
    }
  }
  n_classes_ = n_classes;
  n_features_ = static_cast<int>(x.cols());
}

const std::vector<std::string>& classifier_names() {
  static const std::vector<std::string> names = {"lda", "svm", "svm_linear", "rf", "mlp", "knn"};
  return names;
}

std::unique_ptr<Classifier> make_classifier(const std::string& name, std::uint64_t seed) {
  if (name == "lda") return std::make_unique<Lda>();
  if (name == "svm") return std::make_unique<Svm>();
  if (name == "svm_linear") {
    SvmParams p;
    p.kernel = SvmKernel::kLinear;
    p.c = 1.0;
    return std::make_unique<Svm>(p);
  }
  if (name == "rf") {
    RandomForestParams p;
    p.seed = seed;
    return std::make_unique<RandomForest>(p);
  }
  if (name == "mlp") {
    MlpParams p;
    p.seed = seed;
    return std::make_unique<Mlp>(p);
  }
  if (name == "knn") return std::make_unique<Knn>();
  std::string allowed;
  for (const auto& n : classifier_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw ConfigError("unknown classifier \"" + name + "\"; allowed: " + allowed);
}

void softmax_inplace(Eigen::Ref<Eigen::VectorXd> v) noexcept {
  if (v.size() == 0) return;
  const double m = v.maxCoeff();
  double s = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    v[i] = std::exp(v[i] - m);
    s += v[i];
  }
  v /= s;
}

int argmax(const Eigen::Ref<const Eigen::VectorXd>& v) noexcept {
  int best = 0;
  for (Eigen::Index i = 1; i < v.size(); ++i) {
    if (v[i] > v[best]) best = static_cast<int>(i);
  }
  return best;
}

Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, Eigen::Index rows, Eigen::Index cols,
                                 const std::string& where) {
  if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != rows * cols) {
    throw ModelError(where + " must be an array of " + std::to_string(rows * cols) + " numbers (" +
                     std::to_string(rows) + " x " + std::to_string(cols) + ")");
  }
  Eigen::MatrixXd m(rows, cols);
  std::size_t k = 0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c, ++k) {
      if (!j[k].is_number())
        throw ModelError(where + "[" + std::to_string(k) + "] is not a number");
      m(r, c) = j[k].get<double>();
      if (!std::isfinite(m(r, c))) {
        throw ModelError(where + "[" + std::to_string(k) + "] is not finite");
      }
    }
  }
  return m;
}

nlohmann::json matrix_to_json(const Eigen::MatrixXd& m) {
  auto a = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) a.push_back(m(r, c));
  }
  return a;
}

const nlohmann::json& require(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) {
    throw ModelError(where + ": missing field \"" + key + "\"");
  }
  return j.at(key);
}

}  // namespace digitus::intent
