#pragma once
// Linear discriminant analysis with shrinkage of the pooled covariance (Ledoit-Wolf style
// target mu*I, mu = trace(S)/p):  S_g = (1 - g) S + g mu I.
// Discriminants (Hastie, Tibshirani & Friedman, ESL eq. 4.10):
//   d_k(x) = x' S_g^-1 m_k - 0.5 m_k' S_g^-1 m_k + log pi_k;  P(k|x) = softmax(d).
#include "digitus/intent/classifier.hpp"

namespace digitus::intent {

struct LdaParams {
  double shrinkage = 0.01;  ///< g in [0, 1]; 0 = plain LDA
};

/// LDA as a linear map: scores = W x + b, probabilities = softmax(scores).
class Lda final : public Classifier {
 public:
  explicit Lda(LdaParams p = {}) : p_(p) {}
  std::string type() const override { return "lda"; }
  void train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) override;
  int predict(const Eigen::Ref<const Eigen::VectorXd>& x,
              Eigen::Ref<Eigen::VectorXd> scores) const noexcept override;
  nlohmann::json to_json() const override;
  void from_json(const nlohmann::json& j, const std::string& where) override;
  /// K x p: row k is S_g^-1 m_k.
  [[nodiscard]] const Eigen::MatrixXd& weights() const noexcept { return w_; }
  /// K: -0.5 m_k' S_g^-1 m_k + log pi_k.
  [[nodiscard]] const Eigen::VectorXd& bias() const noexcept { return b_; }

 private:
  LdaParams p_;
  Eigen::MatrixXd w_;
  Eigen::VectorXd b_;
};

}  // namespace digitus::intent
