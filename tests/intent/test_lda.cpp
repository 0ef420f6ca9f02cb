// LDA against the closed-form two-class solution: Fisher direction w = S^-1 (m1 - m0) with the
// pooled covariance S, threshold at the midpoint for equal priors.
#include <catch2/catch.hpp>

#include <cmath>

#include "digitus/common/error.hpp"
#include "digitus/intent/lda.hpp"

using namespace digitus::intent;

namespace {
struct TwoClass {
  Eigen::MatrixXd x;
  Eigen::VectorXi y;
};
TwoClass data() {
  // Correlated within-class scatter, 5 points per class.
  const double off[5][2] = {{1, 1}, {-1, -1}, {1, -0.5}, {-1, 0.5}, {0, 0}};
  TwoClass d;
  d.x.resize(10, 2);
  d.y.resize(10);
  for (int i = 0; i < 5; ++i) {
    d.x.row(i) << 0.0 + off[i][0], 1.0 + off[i][1];
    d.y[i] = 0;
    d.x.row(i + 5) << 3.0 + off[i][0], -1.0 + off[i][1];
    d.y[i + 5] = 1;
  }
  return d;
}
}  // namespace

TEST_CASE("LDA reproduces the Fisher discriminant of two classes", "[lda]") {
  const auto d = data();
  // Independent computation by hand: means, pooled covariance (n - K), 2x2 inverse.
  const double m0[2] = {0, 1}, m1[2] = {3, -1};
  double s00 = 0, s01 = 0, s11 = 0;
  const double off[5][2] = {{1, 1}, {-1, -1}, {1, -0.5}, {-1, 0.5}, {0, 0}};
  for (auto& o : off) {  // both classes share the offsets
    s00 += 2 * o[0] * o[0];
    s01 += 2 * o[0] * o[1];
    s11 += 2 * o[1] * o[1];
  }
  s00 /= 8;
  s01 /= 8;
  s11 /= 8;
  const double det = s00 * s11 - s01 * s01;
  const double dm[2] = {m1[0] - m0[0], m1[1] - m0[1]};
  const double w0 = (s11 * dm[0] - s01 * dm[1]) / det;
  const double w1 = (-s01 * dm[0] + s00 * dm[1]) / det;
  const double b = -0.5 * (w0 * (m0[0] + m1[0]) + w1 * (m0[1] + m1[1]));  // equal priors

  Lda lda(LdaParams{0.0});
  lda.train(d.x, d.y, 2);
  const Eigen::RowVectorXd w = lda.weights().row(1) - lda.weights().row(0);
  CHECK(w[0] == Approx(w0));
  CHECK(w[1] == Approx(w1));
  CHECK(lda.bias()[1] - lda.bias()[0] == Approx(b));

  // Posterior of class 1 is the logistic of the discriminant.
  const Eigen::Vector2d q(1.2, 0.3);
  Eigen::VectorXd p(2);
  (void)lda.predict(q, p);
  CHECK(p[1] == Approx(1.0 / (1.0 + std::exp(-(w0 * q[0] + w1 * q[1] + b)))));
  CHECK(p.sum() == Approx(1.0));
}

TEST_CASE("full shrinkage gives the nearest-mean direction", "[lda]") {
  const auto d = data();
  Lda lda(LdaParams{1.0});
  lda.train(d.x, d.y, 2);
  const Eigen::RowVectorXd w = lda.weights().row(1) - lda.weights().row(0);
  // S_g = mu I: w is parallel to m1 - m0 = (3, -2).
  CHECK(w[0] / w[1] == Approx(3.0 / -2.0));
}

TEST_CASE("LDA rejects bad training sets", "[lda]") {
  Lda lda(LdaParams{0.0});
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(6, 2);
  Eigen::VectorXi y(6);
  y << 0, 0, 0, 1, 1, 1;
  CHECK_THROWS_AS(lda.train(x, y, 2), digitus::DataError);  // singular covariance
  x(0, 0) = std::nan("");
  CHECK_THROWS_WITH(lda.train(x, y, 2), Catch::Matchers::Contains("NaN"));
}
