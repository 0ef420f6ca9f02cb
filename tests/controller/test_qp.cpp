#include <catch2/catch.hpp>

#include <limits>
#include <random>

#include "digitus/controller/qp.hpp"

using namespace digitus::controller;

namespace {
// Brute force: the optimum of a strictly convex QP is the feasible equality-constrained optimum
// over some subset of constraints; try them all (2^m) and keep the best feasible one.
Eigen::VectorXd brute_force(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                            const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  const int n = static_cast<int>(h.rows()), m = static_cast<int>(a.rows());
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x;
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < m; ++i) if (mask & (1 << i)) idx.push_back(i);
    if (static_cast<int>(idx.size()) > n) continue;
    const int k = static_cast<int>(idx.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + k, n + k);
    Eigen::VectorXd rhs(n + k);
    kkt.topLeftCorner(n, n) = h;
    rhs.head(n) = -g;
    for (int r = 0; r < k; ++r) {
      kkt.block(n + r, 0, 1, n) = a.row(idx[r]);
      kkt.block(0, n + r, n, 1) = a.row(idx[r]).transpose();
      rhs[n + r] = b[idx[r]];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(n);
    if (((a * x - b).array() > 1e-9).any()) continue;
    const double f = 0.5 * x.dot(h * x) + g.dot(x);
    if (f < best) {
      best = f;
      best_x = x;
    }
  }
  return best_x;
}
}  // namespace

TEST_CASE("DenseQp finds the brute-force optimum of random small QPs", "[qp]") {
  std::mt19937 rng(12345);
  std::normal_distribution<double> nd(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3, m = 7;
    Eigen::MatrixXd r(n, n);
    for (int i = 0; i < n; ++i) for (int j = 0; j < n; ++j) r(i, j) = nd(rng);
    const Eigen::MatrixXd h = r * r.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) g[i] = 3 * nd(rng);
    Eigen::MatrixXd a(m, n);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) a(i, j) = nd(rng);
      b[i] = std::abs(nd(rng)) + 0.05;  // x = 0 strictly feasible
    }
    DenseQp qp(h, a, 100);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const QpResult res = qp.solve(g, b, x);
    const Eigen::VectorXd xb = brute_force(h, g, a, b);
    INFO("trial " << trial);
    REQUIRE(res.converged);
    CHECK((x - xb).norm() < 1e-7);
    CHECK(((a * x - b).array() <= 1e-9).all());
  }
}

TEST_CASE("DenseQp returns a feasible point when stopped at its iteration bound", "[qp]") {
  const int n = 4;
  const Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd g = -10 * Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  DenseQp qp(h, a, 2);  // needs n + 1 iterations to converge
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const QpResult res = qp.solve(g, b, x);
  CHECK_FALSE(res.converged);
  CHECK(((a * x - b).array() <= 1e-12).all());
}

TEST_CASE("DenseQp reports a working set it cannot factor and stops feasible", "[qp]") {
  // min 1/2 |x|^2 - 10 (x1 + x2) with x1 <= 1 and x1 + 1e-9 x2 <= 1 + 5e-9: x1 <= 1 blocks
  // first at (1, 1); along it the second row blocks at x2 = 5; both active, their S =
  // [[1, 1], [1, 1 + 1e-18]] is singular in double precision.
  const Eigen::MatrixXd h = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd a(2, 2);
  a << 1, 0, 1, 1e-9;
  Eigen::VectorXd b(2), g(2), x = Eigen::VectorXd::Zero(2);
  b << 1, 1 + 5e-9;
  g << -10, -10;
  DenseQp qp(h, a);
  const QpResult r = qp.solve(g, b, x);
  CHECK(r.factor_failed);
  CHECK_FALSE(r.converged);
  CHECK((a * x - b).maxCoeff() <= 1e-12);  // still feasible
  CHECK(x.allFinite());
}
