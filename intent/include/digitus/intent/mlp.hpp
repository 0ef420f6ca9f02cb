#pragma once
// Multilayer perceptron: fully connected layers with ReLU, softmax output, cross-entropy loss
// with L2 weight decay, trained by mini-batch Adam (Kingma & Ba 2015) with He initialisation.
#include <cstdint>
#include <vector>

#include "digitus/intent/classifier.hpp"

namespace digitus::intent {

struct MlpParams {
  std::vector<int> hidden = {64};  ///< hidden layer widths
  int epochs = 200;
  int batch_size = 32;
  double learning_rate = 1e-3;
  double l2 = 1e-4;
  std::uint64_t seed = 1;
};

class Mlp final : public Classifier {
 public:
  explicit Mlp(MlpParams p = {}) : p_(std::move(p)) {}
  std::string type() const override { return "mlp"; }
  void train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) override;
  int predict(const Eigen::Ref<const Eigen::VectorXd>& x,
              Eigen::Ref<Eigen::VectorXd> scores) const noexcept override;
  nlohmann::json to_json() const override;
  void from_json(const nlohmann::json& j, const std::string& where) override;

 private:
  void allocate_scratch();
  MlpParams p_;
  std::vector<Eigen::MatrixXd> w_;  // layer l: out x in
  std::vector<Eigen::VectorXd> b_;
  mutable std::vector<Eigen::VectorXd> act_;  // scratch activations per layer
};

}  // namespace digitus::intent
