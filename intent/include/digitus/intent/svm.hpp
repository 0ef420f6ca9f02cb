#pragma once
// Support vector machines, one-vs-rest, trained by SMO with maximal-violating-pair working set
// selection (Platt 1998; Keerthi et al. 2001; Fan, Chen & Lin 2005, WSS1), soft margin C.
// Kernels: linear (collapsed to one weight vector per class) and RBF exp(-gamma |x - z|^2).
#include "digitus/intent/classifier.hpp"

namespace digitus::intent {

enum class SvmKernel { kLinear, kRbf };

struct SvmParams {
  SvmKernel kernel = SvmKernel::kRbf;
  double c = 10.0;               ///< soft-margin penalty
  double gamma = 0.0;            ///< RBF width; 0 = 1 / n_features (standardised features)
  double tolerance = 1e-3;       ///< KKT tolerance of SMO
  int max_iterations = 200000;   ///< per binary machine
  int max_training_rows = 6000;  ///< the Gram matrix is held in memory (float, n^2)
};

/// One-vs-rest SVM; scores = softmax of the K decision values.
class Svm final : public Classifier {
 public:
  explicit Svm(SvmParams p = {}) : p_(p) {}
  std::string type() const override {
    return p_.kernel == SvmKernel::kLinear ? "svm_linear" : "svm";
  }
  void train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) override;
  int predict(const Eigen::Ref<const Eigen::VectorXd>& x,
              Eigen::Ref<Eigen::VectorXd> scores) const noexcept override;
  nlohmann::json to_json() const override;
  void from_json(const nlohmann::json& j, const std::string& where) override;
  /// Raw decision values f_k(x) (before the softmax); no allocation.
  void decision_values(const Eigen::Ref<const Eigen::VectorXd>& x,
                       Eigen::Ref<Eigen::VectorXd> f) const noexcept;
  [[nodiscard]] Eigen::Index support_vectors() const noexcept { return sv_.rows(); }

 private:
  SvmParams p_;
  double gamma_ = 0.0;
  Eigen::MatrixXd sv_;            // RBF: support vectors (union over the K machines), n_sv x p
  Eigen::MatrixXd coef_;          // RBF: n_sv x K, alpha_i y_i per machine; linear: K x p weights
  Eigen::VectorXd bias_;          // K
  mutable Eigen::VectorXd kbuf_;  // n_sv kernel values (scratch)
};

}  // namespace digitus::intent
