#include "digitus/intent/random_forest.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <utility>

#include "digitus/common/error.hpp"

namespace digitus::intent {
namespace {

// Grows one CART tree (Breiman et al. 1984) with Gini impurity into the flat node arrays.
class TreeBuilder {
 public:
  TreeBuilder(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int k,
              const RandomForestParams& p, int mtry, std::mt19937_64& rng,
              std::vector<RandomForest::Node>& nodes, std::vector<double>& probs)
      : x_(x), y_(y), k_(k), p_(p), mtry_(mtry), rng_(rng), nodes_(nodes), probs_(probs) {
    features_.resize(static_cast<std::size_t>(x.cols()));
    std::iota(features_.begin(), features_.end(), 0);
  }

  int build(std::vector<int>& idx, int depth) {
    const int me = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    std::vector<double> counts(static_cast<std::size_t>(k_), 0.0);
    for (int i : idx) counts[static_cast<std::size_t>(y_[i])] += 1.0;
    const int n = static_cast<int>(idx.size());
    const bool pure =
        std::count_if(counts.begin(), counts.end(), [](double c) { return c > 0; }) <= 1;
    int best_f = -1;
    double best_thr = 0.0, best_score = gini_sum(counts, n);  // weighted impurity n * gini
    if (!pure && depth < p_.max_depth && n >= 2 * p_.min_samples_leaf) {
      // A random subset of mtry features (partial Fisher-Yates).
      for (int m = 0; m < mtry_; ++m) {
        std::uniform_int_distribution<int> pick(m, static_cast<int>(features_.size()) - 1);
        std::swap(features_[static_cast<std::size_t>(m)],
                  features_[static_cast<std::size_t>(pick(rng_))]);
      }
      std::vector<std::pair<double, int>> vals(idx.size());
      std::vector<double> left(static_cast<std::size_t>(k_)), right(static_cast<std::size_t>(k_));
      for (int m = 0; m < mtry_; ++m) {
        const int f = features_[static_cast<std::size_t>(m)];
        for (std::size_t r = 0; r < idx.size(); ++r) vals[r] = {x_(idx[r], f), y_[idx[r]]};
        std::sort(vals.begin(), vals.end());
        std::fill(left.begin(), left.end(), 0.0);
        right = counts;
        for (int r = 0; r + 1 < n; ++r) {
          left[static_cast<std::size_t>(vals[static_cast<std::size_t>(r)].second)] += 1.0;
          right[static_cast<std::size_t>(vals[static_cast<std::size_t>(r)].second)] -= 1.0;
          const int nl = r + 1, nr = n - nl;
          if (vals[static_cast<std::size_t>(r)].first ==
              vals[static_cast<std::size_t>(r + 1)].first)
            continue;
          if (nl < p_.min_samples_leaf || nr < p_.min_samples_leaf) continue;
          const double score = gini_sum(left, nl) + gini_sum(right, nr);
          if (score < best_score - 1e-12) {
            best_score = score;
            best_f = f;
            best_thr = 0.5 * (vals[static_cast<std::size_t>(r)].first +
                              vals[static_cast<std::size_t>(r + 1)].first);
          }
        }
      }
    }
    if (best_f < 0) {
      nodes_[static_cast<std::size_t>(me)].leaf_offset = static_cast<int>(probs_.size());
      for (double c : counts) probs_.push_back(c / n);
      return me;
    }
    std::vector<int> li, ri;
    for (int i : idx) (x_(i, best_f) <= best_thr ? li : ri).push_back(i);
    idx.clear();
    idx.shrink_to_fit();
    const int l = build(li, depth + 1);
    const int r = build(ri, depth + 1);
    auto& node = nodes_[static_cast<std::size_t>(me)];
    node.feature = best_f;
    node.threshold = best_thr;
    node.left = l;
    node.right = r;
    return me;
  }

 private:
  // n * Gini = n - sum_c n_c^2 / n.
  static double gini_sum(const std::vector<double>& counts, int n) {
    if (n == 0) return 0.0;
    double s = 0.0;
    for (double c : counts) s += c * c;
    return n - s / n;
  }
  const Eigen::MatrixXd& x_;
  const Eigen::VectorXi& y_;
  int k_;
  const RandomForestParams& p_;
  int mtry_;
  std::mt19937_64& rng_;
  std::vector<RandomForest::Node>& nodes_;
  std::vector<double>& probs_;
  std::vector<int> features_;
};

}  // namespace

void RandomForest::train(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, int n_classes) {
  check_training_set(x, y, n_classes);
  if (p_.trees < 1 || p_.max_depth < 1 || p_.min_samples_leaf < 1 || p_.max_features < 0) {
    throw ConfigError("rf: trees, max_depth and min_samples_leaf must be >= 1, max_features >= 0");
  }
  const int p = static_cast<int>(x.cols());
  int mtry = p_.max_features > 0 ? p_.max_features
                                 : static_cast<int>(std::lround(std::sqrt(static_cast<double>(p))));
  mtry = std::clamp(mtry, 1, p);
  nodes_.clear();
  roots_.clear();
  leaf_probs_.clear();
  std::mt19937_64 rng(p_.seed);
  const int n = static_cast<int>(x.rows());
  std::uniform_int_distribution<int> draw(0, n - 1);
  TreeBuilder builder(x, y, n_classes, p_, mtry, rng, nodes_, leaf_probs_);
  for (int t = 0; t < p_.trees; ++t) {
    std::vector<int> idx(static_cast<std::size_t>(n));
    for (int& i : idx) i = draw(rng);  // bootstrap sample
    roots_.push_back(builder.build(idx, 0));
  }
}

int RandomForest::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                          Eigen::Ref<Eigen::VectorXd> scores) const noexcept {
  scores.setZero();
  for (int root : roots_) {
    int at = root;
    while (nodes_[static_cast<std::size_t>(at)].feature >= 0) {
      const Node& nd = nodes_[static_cast<std::size_t>(at)];
      at = x[nd.feature] <= nd.threshold ? nd.left : nd.right;
    }
    const int off = nodes_[static_cast<std::size_t>(at)].leaf_offset;
    for (int c = 0; c < n_classes_; ++c)
      scores[c] += leaf_probs_[static_cast<std::size_t>(off + c)];
  }
  if (!roots_.empty()) scores /= static_cast<double>(roots_.size());
  return argmax(scores);
}

nlohmann::json RandomForest::to_json() const {
  auto feat = nlohmann::json::array(), thr = nlohmann::json::array(),
       left = nlohmann::json::array(), right = nlohmann::json::array(),
       leaf = nlohmann::json::array();
  for (const auto& nd : nodes_) {
    feat.push_back(nd.feature);
    thr.push_back(nd.threshold);
    left.push_back(nd.left);
    right.push_back(nd.right);
    leaf.push_back(nd.leaf_offset);
  }
  return {{"type", type()},
          {"trees", p_.trees},
          {"max_depth", p_.max_depth},
          {"min_samples_leaf", p_.min_samples_leaf},
          {"max_features", p_.max_features},
          {"seed", p_.seed},
          {"classes", n_classes_},
          {"features", n_features_},
          {"roots", roots_},
          {"node_feature", feat},
          {"node_threshold", thr},
          {"node_left", left},
          {"node_right", right},
          {"node_leaf", leaf},
          {"leaf_probs", leaf_probs_}};
}

void RandomForest::from_json(const nlohmann::json& j, const std::string& where) {
  p_.trees = require(j, "trees", where).get<int>();
  p_.max_depth = require(j, "max_depth", where).get<int>();
  p_.min_samples_leaf = require(j, "min_samples_leaf", where).get<int>();
  p_.max_features = require(j, "max_features", where).get<int>();
  p_.seed = require(j, "seed", where).get<std::uint64_t>();
  n_classes_ = require(j, "classes", where).get<int>();
  n_features_ = require(j, "features", where).get<int>();
  roots_ = require(j, "roots", where).get<std::vector<int>>();
  const auto feat = require(j, "node_feature", where).get<std::vector<int>>();
  const auto thr = require(j, "node_threshold", where).get<std::vector<double>>();
  const auto left = require(j, "node_left", where).get<std::vector<int>>();
  const auto right = require(j, "node_right", where).get<std::vector<int>>();
  const auto leaf = require(j, "node_leaf", where).get<std::vector<int>>();
  leaf_probs_ = require(j, "leaf_probs", where).get<std::vector<double>>();
  const std::size_t nn = feat.size();
  if (thr.size() != nn || left.size() != nn || right.size() != nn || leaf.size() != nn) {
    throw ModelError(where + ": rf node arrays have different lengths");
  }
  nodes_.resize(nn);
  const int n_nodes = static_cast<int>(nn);
  for (std::size_t i = 0; i < nn; ++i) {
    auto& nd = nodes_[i];
    nd = {feat[i], thr[i], left[i], right[i], leaf[i]};
    // Validate links so that predict() can never index out of range or loop.
    const int self = static_cast<int>(i);
    if (nd.feature >= 0) {
      if (nd.feature >= n_features_ || nd.left <= self || nd.right <= self || nd.left >= n_nodes ||
          nd.right >= n_nodes) {
        throw ModelError(where + ": rf node " + std::to_string(i) + " has invalid links");
      }
    } else if (nd.leaf_offset < 0 ||
               static_cast<std::size_t>(nd.leaf_offset + n_classes_) > leaf_probs_.size()) {
      throw ModelError(where + ": rf leaf " + std::to_string(i) + " has an invalid offset");
    }
  }
  for (int r : roots_) {
    if (r < 0 || r >= n_nodes) throw ModelError(where + ": rf root out of range");
  }
}

}  // namespace digitus::intent
