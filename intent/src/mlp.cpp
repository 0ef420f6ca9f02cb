#include "digitus/intent/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "digitus/common/error.hpp"

namespace digitus::intent {

void Mlp::allocate_scratch() {
  act_.clear();
  for (const auto& w : w_) act_.emplace_back(w.rows());
}

void Mlp::train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) {
  check_training_set(x, y, n_classes);
  if (p_.epochs < 1 || p_.batch_size < 1 || !(p_.learning_rate > 0.0) || !(p_.l2 >= 0.0)) {
    throw ConfigError("mlp: epochs and batch_size must be >= 1, learning_rate > 0, l2 >= 0");
  }
  for (int h : p_.hidden) {
    if (h < 1) throw ConfigError("mlp: hidden layer widths must be >= 1");
  }
  std::mt19937_64 rng(p_.seed);
  std::vector<int> sizes = {static_cast<int>(x.cols())};
  sizes.insert(sizes.end(), p_.hidden.begin(), p_.hidden.end());
  sizes.push_back(n_classes);
  const std::size_t layers = sizes.size() - 1;
  w_.clear();
  b_.clear();
  for (std::size_t l = 0; l < layers; ++l) {
    // He initialisation, N(0, 2 / fan_in) (He et al. 2015).
    std::normal_distribution<double> nd(0.0, std::sqrt(2.0 / sizes[l]));
    Eigen::MatrixXd w(sizes[l + 1], sizes[l]);
    for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = nd(rng);
    w_.push_back(w);
    b_.push_back(Eigen::VectorXd::Zero(sizes[l + 1]));
  }
  // Adam state (Kingma & Ba 2015, Algorithm 1).
  constexpr double kB1 = 0.9, kB2 = 0.999, kEps = 1e-8;
  std::vector<Eigen::MatrixXd> mw, vw;
  std::vector<Eigen::VectorXd> mb, vb;
  for (std::size_t l = 0; l < layers; ++l) {
    mw.push_back(Eigen::MatrixXd::Zero(w_[l].rows(), w_[l].cols()));
    vw.push_back(mw.back());
    mb.push_back(Eigen::VectorXd::Zero(b_[l].size()));
    vb.push_back(mb.back());
  }
  const int n = static_cast<int>(x.rows());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::vector<Eigen::MatrixXd> a(layers + 1);  // activations, column per sample
  long step = 0;
  for (int epoch = 0; epoch < p_.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    for (int start = 0; start < n; start += p_.batch_size) {
      const int bs = std::min(p_.batch_size, n - start);
      a[0].resize(x.cols(), bs);
      Eigen::MatrixXd target = Eigen::MatrixXd::Zero(n_classes, bs);
      for (int r = 0; r < bs; ++r) {
        const int i = order[static_cast<std::size_t>(start + r)];
        a[0].col(r) = x.row(i).transpose();
        target(y[i], r) = 1.0;
      }
      for (std::size_t l = 0; l < layers; ++l) {
        a[l + 1] = (w_[l] * a[l]).colwise() + b_[l];
        if (l + 1 < layers) a[l + 1] = a[l + 1].cwiseMax(0.0);  // ReLU
      }
      for (int r = 0; r < bs; ++r) softmax_inplace(a[layers].col(r));
      // Cross-entropy gradient at the softmax input: (P - Y) / batch.
      Eigen::MatrixXd delta = (a[layers] - target) / static_cast<double>(bs);
      ++step;
      const double c1 = 1.0 - std::pow(kB1, static_cast<double>(step));
      const double c2 = 1.0 - std::pow(kB2, static_cast<double>(step));
      for (std::size_t l = layers; l-- > 0;) {
        const Eigen::MatrixXd gw = delta * a[l].transpose() + p_.l2 * w_[l];
        const Eigen::VectorXd gb = delta.rowwise().sum();
        if (l > 0) {
          delta = (w_[l].transpose() * delta)
                      .cwiseProduct((a[l].array() > 0.0).cast<double>().matrix());
        }
        mw[l] = kB1 * mw[l] + (1 - kB1) * gw;
        vw[l] = kB2 * vw[l] + (1 - kB2) * gw.cwiseAbs2();
        mb[l] = kB1 * mb[l] + (1 - kB1) * gb;
        vb[l] = kB2 * vb[l] + (1 - kB2) * gb.cwiseAbs2();
        w_[l].array() -=
            p_.learning_rate * (mw[l].array() / c1) / ((vw[l].array() / c2).sqrt() + kEps);
        b_[l].array() -=
            p_.learning_rate * (mb[l].array() / c1) / ((vb[l].array() / c2).sqrt() + kEps);
      }
    }
  }
  allocate_scratch();
}

int Mlp::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                 Eigen::Ref<Eigen::VectorXd> scores) const noexcept {
  const std::size_t layers = w_.size();
  for (std::size_t l = 0; l < layers; ++l) {
    Eigen::VectorXd& out = act_[l];
    if (l == 0) {
      out.noalias() = w_[0] * x;
    } else {
      out.noalias() = w_[l] * act_[l - 1];
    }
    out += b_[l];
    if (l + 1 < layers) out = out.cwiseMax(0.0);
  }
  scores = act_[layers - 1];
  softmax_inplace(scores);
  return argmax(scores);
}

nlohmann::json Mlp::to_json() const {
  auto layers = nlohmann::json::array();
  for (std::size_t l = 0; l < w_.size(); ++l) {
    layers.push_back({{"rows", w_[l].rows()},
                      {"cols", w_[l].cols()},
                      {"weights", matrix_to_json(w_[l])},
                      {"bias", matrix_to_json(b_[l])}});
  }
  return {{"type", type()},
          {"hidden", p_.hidden},
          {"epochs", p_.epochs},
          {"batch_size", p_.batch_size},
          {"learning_rate", p_.learning_rate},
          {"l2", p_.l2},
          {"seed", p_.seed},
          {"classes", n_classes_},
          {"features", n_features_},
          {"layers", layers}};
}

void Mlp::from_json(const nlohmann::json& j, const std::string& where) {
  p_.hidden = require(j, "hidden", where).get<std::vector<int>>();
  p_.epochs = require(j, "epochs", where).get<int>();
  p_.batch_size = require(j, "batch_size", where).get<int>();
  p_.learning_rate = require(j, "learning_rate", where).get<double>();
  p_.l2 = require(j, "l2", where).get<double>();
  p_.seed = require(j, "seed", where).get<std::uint64_t>();
  n_classes_ = require(j, "classes", where).get<int>();
  n_features_ = require(j, "features", where).get<int>();
  const auto& layers = require(j, "layers", where);
  if (!layers.is_array() || layers.size() != p_.hidden.size() + 1) {
    throw ModelError(where + ": mlp layers must hold " + std::to_string(p_.hidden.size() + 1) +
                     " layers");
  }
  w_.clear();
  b_.clear();
  Eigen::Index in = n_features_;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string lw = where + ": layers[" + std::to_string(l) + "]";
    const auto rows = require(layers[l], "rows", lw).get<Eigen::Index>();
    const auto cols = require(layers[l], "cols", lw).get<Eigen::Index>();
    const Eigen::Index expect = l < p_.hidden.size() ? p_.hidden[l] : n_classes_;
    if (cols != in || rows != expect) {
      throw ModelError(lw + " is " + std::to_string(rows) + " x " + std::to_string(cols) +
                       ", expected " + std::to_string(expect) + " x " + std::to_string(in));
    }
    w_.push_back(matrix_from_json(require(layers[l], "weights", lw), rows, cols, lw + ".weights"));
    b_.push_back(matrix_from_json(require(layers[l], "bias", lw), rows, 1, lw + ".bias"));
    in = rows;
  }
  allocate_scratch();
}

}  // namespace digitus::intent
