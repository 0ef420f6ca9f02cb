// Each feature against a value computed by hand on x = [1, -2, 3, 3, -1].
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "digitus/common/error.hpp"
#include "digitus/intent/features.hpp"

using namespace digitus::intent;

namespace {
Eigen::VectorXd short_signal() { return (Eigen::VectorXd(5) << 1, -2, 3, 3, -1).finished(); }
}  // namespace

TEST_CASE("Hudgins features match hand computation", "[features]") {
  const auto x = short_signal();
  CHECK(mav(x) == Approx(2.0));  // (1+2+3+3+1)/5
  CHECK(wl(x) == Approx(12.0));  // 3+5+0+4
  CHECK(zc(x, 0.0) == 3);        // (1,-2) (-2,3) (3,-1)
  CHECK(zc(x, 4.0) == 2);        // |1+2| = 3 < 4 drops the first
  CHECK(ssc(x, 0.0) == 1);       // only i=1: (-3)(-5) = 15; flat products are 0
  CHECK(ssc(x, 15.0) == 1);
  CHECK(ssc(x, 15.5) == 0);
}

TEST_CASE("amplitude features match hand computation", "[features]") {
  const auto x = short_signal();
  CHECK(rms(x) == Approx(std::sqrt(24.0 / 5.0)));
  CHECK(var(x) == Approx(20.8 / 4.0));  // mean 0.8, squared deviations sum 20.8
  CHECK(iav(x) == Approx(10.0));
  CHECK(wamp(x, 4.0) == 2);  // |diffs| = 3, 5, 0, 4
  CHECK(wamp(x, 3.0) == 3);
  CHECK(log_detector(x, 0.0) == Approx(std::pow(18.0, 0.2)));  // geometric mean of |x|
}

TEST_CASE("Hjorth parameters match hand computation", "[features]") {
  const auto x = short_signal();
  double h[3];
  hjorth(x, h);
  const double v0 = 24.0 / 5.0 - 0.8 * 0.8;   // var(x), 1/N
  const double v1 = 50.0 / 4.0 - 0.25;        // x' = [-3, 5, 0, -4]
  const double v2 = 105.0 / 3.0 - 1.0 / 9.0;  // x'' = [8, -5, -4]
  CHECK(h[0] == Approx(v0));
  CHECK(h[1] == Approx(std::sqrt(v1 / v0)));
  CHECK(h[2] == Approx(std::sqrt(v2 / v1) / std::sqrt(v1 / v0)));
}

TEST_CASE("AR4 equals the least-squares solution of the regression", "[features]") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  Eigen::VectorXd x(40);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = g(rng);
  // Independent: build the 36 x 4 regression and solve it by QR.
  Eigen::MatrixXd phi(36, 4);
  Eigen::VectorXd target(36);
  for (int n = 4; n < 40; ++n) {
    for (int k = 1; k <= 4; ++k) phi(n - 4, k - 1) = x[n - k];
    target[n - 4] = x[n];
  }
  const Eigen::VectorXd expect = phi.colPivHouseholderQr().solve(target);
  double a[4];
  ar4(x, a);
  for (int k = 0; k < 4; ++k) CHECK(a[k] == Approx(expect[k]).margin(1e-10));
}

TEST_CASE("AR4 recovers a known AR(2) process and is zero on a constant window", "[features]") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(20000);
  for (Eigen::Index i = 2; i < x.size(); ++i) x[i] = 0.5 * x[i - 1] - 0.3 * x[i - 2] + g(rng);
  double a[4];
  ar4(x, a);
  CHECK(a[0] == Approx(0.5).margin(0.03));
  CHECK(a[1] == Approx(-0.3).margin(0.03));
  CHECK(a[2] == Approx(0.0).margin(0.03));
  CHECK(a[3] == Approx(0.0).margin(0.03));
  ar4(Eigen::VectorXd::Constant(50, 0.0), a);
  CHECK((a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0 && a[3] == 0.0));
}

TEST_CASE("feature sets by name and extractor layout", "[features]") {
  CHECK(parse_feature_set("htd").size() == 4);
  CHECK(parse_feature_set("tdar").size() == 5);
  CHECK(parse_feature_set("mav,rms").size() == 2);
  CHECK_THROWS_AS(parse_feature_set("mav,bogus"), digitus::ConfigError);
  CHECK_THROWS_WITH(parse_feature_set("bogus"), Catch::Matchers::Contains("allowed"));

  // Two channels: channel 1 is -2 x channel 0. Layout is feature-major.
  Window w(5, 2);
  w.col(0) = short_signal();
  w.col(1) = -2.0 * short_signal();
  const FeatureExtractor fx(parse_feature_set("mav,wl,ar4"), 2);
  REQUIRE(fx.size() == 2 * (1 + 1 + 4));
  Eigen::VectorXd f(fx.size());
  fx.extract(w, f);
  CHECK(f[0] == Approx(2.0));
  CHECK(f[1] == Approx(4.0));
  CHECK(f[2] == Approx(12.0));
  CHECK(f[3] == Approx(24.0));
  CHECK(fx.names()[5] == "ar4.1[1]");
  CHECK(fx.names()[7] == "ar4.2[1]");
}

TEST_CASE("feature thresholds are validated", "[features]") {
  FeatureParams p;
  p.zc_threshold = -1;
  CHECK_THROWS_WITH(p.validate(), Catch::Matchers::Contains("zc_threshold"));
}
