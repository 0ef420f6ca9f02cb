#pragma once
// k-nearest neighbours, Euclidean distance, brute force over the stored training set.
// Scores are the vote fractions of the k nearest; ties between classes go to the class of the
// nearest neighbour among the tied ones.
#include "digitus/intent/classifier.hpp"

namespace digitus::intent {

struct KnnParams {
  int k = 5;
};

class Knn final : public Classifier {
 public:
  explicit Knn(KnnParams p = {}) : p_(p) {}
  std::string type() const override { return "knn"; }
  void train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) override;
  int predict(const Eigen::Ref<const Eigen::VectorXd>& x,
              Eigen::Ref<Eigen::VectorXd> scores) const noexcept override;
  nlohmann::json to_json() const override;
  void from_json(const nlohmann::json& j, const std::string& where) override;
  [[nodiscard]] int k() const noexcept { return p_.k; }

 private:
  void allocate_scratch();
  KnnParams p_;
  Eigen::MatrixXd x_;  // p x n (column per training sample: contiguous distance loop)
  Eigen::VectorXi y_;
  mutable Eigen::VectorXd best_d_;  // k smallest squared distances, ascending
  mutable Eigen::VectorXi best_i_;
};

}  // namespace digitus::intent
