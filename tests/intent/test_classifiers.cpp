// Every classifier well above chance on separable synthetic EMG, deterministic with a seed,
// saved and loaded to identical predictions; k-NN and SVM against independent computations.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>

#include "digitus/common/error.hpp"
#include "digitus/intent/evaluation.hpp"
#include "digitus/intent/knn.hpp"
#include "digitus/intent/model_file.hpp"
#include "digitus/intent/svm.hpp"
#include "synthetic_data.hpp"

using namespace digitus::intent;
using digitus::intent::testing::synthetic_recording;

namespace {
struct Split {
  FeatureData train, test;
  ChannelScale scale;
};
const Split& split() {
  static const Split s = [] {
    Split out;
    const std::vector<Recording> tr = {synthetic_recording(11)};
    const std::vector<Recording> te = {synthetic_recording(12, 1)};
    out.scale = fit_channel_scale(tr, 0);
    const FeatureExtractor fx(parse_feature_set("htd"), 8);
    out.train = featurize(tr, WindowConfig{}, fx, out.scale, 0);
    out.test = featurize(te, WindowConfig{}, fx, out.scale, 0);
    return out;
  }();
  return s;
}
}  // namespace

TEST_CASE("every classifier is far above chance on separable synthetic EMG", "[classifier]") {
  const auto& s = split();
  REQUIRE(s.train.x.rows() == 6 * 2 * 17);
  for (const auto& name : classifier_names()) {
    DYNAMIC_SECTION(name) {
      TrainOptions opt;
      opt.classifier = name;
      opt.seed = 5;
      const IntentModel m = fit_model(s.train, opt, s.scale);
      const auto metrics = evaluate(s.test.labels, m.predict_labels(s.test.x), m.classes);
      INFO(name << " accuracy " << metrics.accuracy);
      CHECK(metrics.accuracy > 0.9);  // chance is 1/6
    }
  }
}

TEST_CASE("save/load gives identical scores and training is deterministic", "[classifier][file]") {
  const auto& s = split();
  for (const auto& name : classifier_names()) {
    DYNAMIC_SECTION(name) {
      TrainOptions opt;
      opt.classifier = name;
      opt.seed = 9;
      const IntentModel m = fit_model(s.train, opt, s.scale);
      const std::string path = "test_intent_model_" + name + ".json";
      save_intent_model(m, path);
      const IntentModel back = load_intent_model(path);
      std::remove(path.c_str());
      Eigen::MatrixXd z = s.test.x;
      m.standardise(z);
      Eigen::VectorXd a(6), b(6);
      for (Eigen::Index r = 0; r < z.rows(); ++r) {
        const int pa = m.classifier->predict(z.row(r).transpose(), a);
        const int pb = back.classifier->predict(z.row(r).transpose(), b);
        REQUIRE(pa == pb);
        REQUIRE(a == b);  // bit-identical: JSON keeps doubles round-trip exact
      }
      const IntentModel again = fit_model(s.train, opt, s.scale);
      CHECK(to_json(again).dump() == to_json(m).dump());
    }
  }
}

TEST_CASE("k-NN equals a brute-force sort of all distances", "[classifier][knn]") {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g;
  const int n = 60, p = 3, k = 5, classes = 3;
  Eigen::MatrixXd x(n, p);
  Eigen::VectorXi y(n);
  for (int i = 0; i < n; ++i) {
    y[i] = i % classes;
    for (int j = 0; j < p; ++j) x(i, j) = g(rng) + (j == y[i] ? 1.0 : 0.0);
  }
  Knn knn(KnnParams{k});
  knn.train(x, y, classes);
  Eigen::VectorXd scores(classes);
  for (int q = 0; q < 50; ++q) {
    Eigen::VectorXd v(p);
    for (int j = 0; j < p; ++j) v[j] = g(rng);
    std::vector<int> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
      return (x.row(a).transpose() - v).squaredNorm() < (x.row(b).transpose() - v).squaredNorm();
    });
    std::vector<int> votes(classes, 0);
    for (int r = 0; r < k; ++r) votes[static_cast<std::size_t>(y[idx[r]])]++;
    const int top = *std::max_element(votes.begin(), votes.end());
    int expect = -1;
    for (int r = 0; r < k && expect < 0; ++r) {
      if (votes[static_cast<std::size_t>(y[idx[r]])] == top) expect = y[idx[r]];
    }
    const int got = knn.predict(v, scores);
    CHECK(got == expect);
    for (int c = 0; c < classes; ++c)
      CHECK(scores[c] == Approx(votes[static_cast<std::size_t>(c)] / double(k)));
  }
}

TEST_CASE("linear SVM finds the maximum-margin separator", "[classifier][svm]") {
  // Class 0 at x1 = 0, class 1 at x1 = 2: the max-margin hyperplane is x1 = 1 with
  // f_1(x) = x1 - 1 (margin 1 at the support vectors), and f_0 = -f_1.
  Eigen::MatrixXd x(4, 2);
  x << 0, 0, 0, 1, 2, 0, 2, 1;
  Eigen::VectorXi y(4);
  y << 0, 0, 1, 1;
  SvmParams p;
  p.kernel = SvmKernel::kLinear;
  p.c = 100.0;
  p.tolerance = 1e-8;
  Svm svm(p);
  svm.train(x, y, 2);
  Eigen::VectorXd f(2);
  svm.decision_values(Eigen::Vector2d(3.0, 5.0), f);
  CHECK(f[1] == Approx(2.0).margin(1e-6));
  CHECK(f[0] == Approx(-2.0).margin(1e-6));
  svm.decision_values(Eigen::Vector2d(1.0, -4.0), f);
  CHECK(f[1] == Approx(0.0).margin(1e-6));
}

TEST_CASE("RBF SVM separates XOR, which no linear boundary can", "[classifier][svm]") {
  Eigen::MatrixXd x(4, 2);
  x << 0, 0, 1, 1, 0, 1, 1, 0;
  Eigen::VectorXi y(4);
  y << 0, 0, 1, 1;
  SvmParams p;
  p.gamma = 2.0;
  p.c = 100.0;
  Svm svm(p);
  svm.train(x, y, 2);
  Eigen::VectorXd s(2);
  for (int i = 0; i < 4; ++i) CHECK(svm.predict(x.row(i).transpose(), s) == y[i]);
}

TEST_CASE("unknown classifier names list the allowed ones", "[classifier]") {
  CHECK_THROWS_WITH(make_classifier("bayes"), Catch::Matchers::Contains("lda"));
}

TEST_CASE("blocked k-fold keeps every class in every fold", "[classifier][kfold]") {
  const auto& s = split();
  // 2 segments per class x 17 windows: fold j of k = 4 holds windows at positions
  // [j*17/4, (j+1)*17/4) of every segment.
  REQUIRE(s.train.segment.size() == s.train.x.rows());
  CHECK(s.train.segment.maxCoeff() == 11);
  CHECK(s.train.position.maxCoeff() == 16);
  TrainOptions opt;
  opt.classifier = "lda";
  CHECK(cross_validate(s.train, opt, s.scale, 4) > 0.9);
  CHECK_THROWS_AS(cross_validate(s.train, opt, s.scale, 1), digitus::ConfigError);
}
