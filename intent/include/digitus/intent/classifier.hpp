#pragma once
// One interface for the grasp classifiers (LDA, linear/RBF SVM, random forest, MLP, k-NN).
// Training is offline (may allocate and throw); predict() is the per-window path: it writes
// into caller buffers, never allocates and never throws.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace digitus::intent {

/// A trained multi-class classifier over feature vectors. Classes are indices 0..K-1 (the
/// model file maps them to the user's labels).
class Classifier {
 public:
  virtual ~Classifier() = default;
  /// Short type name used in model files and reports ("lda", "svm", ...).
  [[nodiscard]] virtual std::string type() const = 0;
  /// x: one row per sample; y: class index per row in [0, n_classes). Throws DataError on
  /// mismatched sizes, non-finite values or a class with no sample (where it matters).
  virtual void train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) = 0;
  /// Writes one score per class into `scores` (size n_classes()) and returns the argmax.
  /// Scores are probabilities (sum 1) for lda, rf, mlp, knn; for svm a softmax of the
  /// one-vs-rest margins (a confidence, not a calibrated probability). Not reentrant:
  /// classifiers use internal scratch buffers sized at train/load time.
  [[nodiscard]] virtual int predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    Eigen::Ref<Eigen::VectorXd> scores) const noexcept = 0;
  /// Parameters and learned state.
  [[nodiscard]] virtual nlohmann::json to_json() const = 0;
  /// Restores from to_json(); throws ModelError naming `where` and the field.
  virtual void from_json(const nlohmann::json& j, const std::string& where) = 0;

  [[nodiscard]] int n_classes() const noexcept { return n_classes_; }
  [[nodiscard]] int n_features() const noexcept { return n_features_; }

 protected:
  /// Common checks of train() inputs; sets n_classes_ and n_features_.
  void check_training_set(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes);
  int n_classes_ = 0;
  int n_features_ = 0;
};

/// The classifier names accepted by make_classifier().
const std::vector<std::string>& classifier_names();
/// Creates an untrained classifier with default parameters and the given seed:
/// "lda", "svm" (RBF kernel), "svm_linear", "rf", "mlp", "knn". Throws ConfigError otherwise.
std::unique_ptr<Classifier> make_classifier(const std::string& name, std::uint64_t seed = 1);

// Helpers shared by the implementations (and tests).
/// In-place softmax of v, stable against overflow.
void softmax_inplace(Eigen::Ref<Eigen::VectorXd> v) noexcept;
/// Index of the largest element (the first one on ties).
int argmax(const Eigen::Ref<const Eigen::VectorXd>& v) noexcept;
/// Reads a JSON array of numbers into a matrix with the given shape; throws ModelError.
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, Eigen::Index rows, Eigen::Index cols,
                                 const std::string& where);
/// Row-major flat array.
nlohmann::json matrix_to_json(const Eigen::MatrixXd& m);
/// Field accessor with a clear error: `where`: missing field "key".
const nlohmann::json& require(const nlohmann::json& j, const char* key, const std::string& where);

}  // namespace digitus::intent
