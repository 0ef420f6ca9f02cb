#pragma once
// Random forest (Breiman 2001): CART trees grown on bootstrap samples with Gini impurity and
// a random subset of sqrt(p) features tried at each split; probabilities are the mean of the
// trees' leaf class frequencies.
#include <cstdint>
#include <vector>

#include "digitus/intent/classifier.hpp"

namespace digitus::intent {

struct RandomForestParams {
  int trees = 60;
  int max_depth = 14;
  int min_samples_leaf = 1;
  int max_features = 0;  ///< features tried per split; 0 = round(sqrt(p))
  std::uint64_t seed = 1;
};

class RandomForest final : public Classifier {
 public:
  explicit RandomForest(RandomForestParams p = {}) : p_(p) {}
  std::string type() const override { return "rf"; }
  void train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) override;
  int predict(const Eigen::Ref<const Eigen::VectorXd>& x,
              Eigen::Ref<Eigen::VectorXd> scores) const noexcept override;
  nlohmann::json to_json() const override;
  void from_json(const nlohmann::json& j, const std::string& where) override;

  /// Flat node storage of all trees. feature < 0 marks a leaf whose class distribution
  /// starts at leaf_offset in leaf_probs_.
  struct Node {
    int feature = -1;
    double threshold = 0.0;  ///< go left when x[feature] <= threshold
    int left = -1, right = -1;
    int leaf_offset = -1;
  };

 private:
  RandomForestParams p_;
  std::vector<Node> nodes_;
  std::vector<int> roots_;
  std::vector<double> leaf_probs_;
};

}  // namespace digitus::intent
