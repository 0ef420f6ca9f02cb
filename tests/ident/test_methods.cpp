// Estimation methods against known systems and independent computations.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <string>
#include <vector>

#include "digitus/controller/poly.hpp"
#include "digitus/ident/dataset.hpp"
#include "digitus/ident/evaluate.hpp"
#include "digitus/ident/methods.hpp"
#include "helpers.hpp"

using namespace digitus::ident;
using digitus::ident::test::diff_eq;
using digitus::ident::test::rbs;
using digitus::ident::test::white;

namespace {

// Largest distance from each true pole to its nearest estimated pole.
double pole_error(const std::vector<std::complex<double>>& est,
                  const std::vector<std::complex<double>>& truth) {
  double worst = 0.0;
  for (const auto& z : truth) {
    double best = 1e9;
    for (const auto& w : est) best = std::min(best, std::abs(z - w));
    worst = std::max(worst, best);
  }
  return est.size() == truth.size() ? worst : 1e9;
}

// Independent least squares: regressor written out row by row, normal equations summed in
// loops, solved by Gauss-Jordan elimination with partial pivoting (no Eigen decomposition).
std::vector<double> brute_force_ls(const Eigen::VectorXd& y, const Eigen::VectorXd& u, int na,
                                   int nb, int nk) {
  const int p = na + nb;
  std::vector<std::vector<double>> m(p, std::vector<double>(p + 1, 0.0));
  const int t0 = std::max(na, nk + nb - 1);
  for (int t = t0; t < y.size(); ++t) {
    std::vector<double> phi;
    for (int i = 1; i <= na; ++i) phi.push_back(-y[t - i]);
    for (int j = 0; j < nb; ++j) phi.push_back(u[t - nk - j]);
    for (int r = 0; r < p; ++r) {
      for (int c = 0; c < p; ++c) m[r][c] += phi[r] * phi[c];
      m[r][p] += phi[r] * y[t];
    }
  }
  for (int c = 0; c < p; ++c) {
    int piv = c;
    for (int r = c + 1; r < p; ++r) {
      if (std::abs(m[r][c]) > std::abs(m[piv][c])) piv = r;
    }
    std::swap(m[c], m[piv]);
    for (int r = 0; r < p; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (int k = c; k <= p; ++k) m[r][k] -= f * m[c][k];
    }
  }
  std::vector<double> th(p);
  for (int r = 0; r < p; ++r) th[r] = m[r][p] / m[r][r];
  return th;
}

}  // namespace

TEST_CASE("ARX recovers the exact coefficients of a known system from noise-free data",
          "[arx]") {
  // MATLAB convention: nk = 2 samples before b0 acts.
  const std::vector<double> a{1.0, -1.5, 0.7}, b{1.0, 0.5};
  const Eigen::VectorXd u = rbs(600, 1);
  const Eigen::VectorXd y = diff_eq(a, b, 2, u);
  const Estimate e = arx(y, u, Structure{2, 2, 2});
  REQUIRE(e.a.size() == 3);
  REQUIRE(e.b.size() == 2);
  CHECK(e.nk == 2);
  CHECK(std::abs(e.a[0] - 1.0) < 1e-12);
  CHECK(std::abs(e.a[1] - a[1]) < 1e-9);
  CHECK(std::abs(e.a[2] - a[2]) < 1e-9);
  CHECK(std::abs(e.b[0] - b[0]) < 1e-9);
  CHECK(std::abs(e.b[1] - b[1]) < 1e-9);
  CHECK(e.warnings.empty());
}

TEST_CASE("ARX equals an independent least-squares solve on noisy data", "[arx]") {
  const std::vector<double> a{1.0, -1.2, 0.5, -0.1}, b{0.4, -0.2, 0.3};
  const Eigen::VectorXd u = rbs(2000, 3, 2);
  const Eigen::VectorXd v = white(2000, 4, 0.3);
  const Eigen::VectorXd y = diff_eq(a, b, 1, u, &v);
  for (const auto& s : {Structure{3, 3, 1}, Structure{2, 2, 1}, Structure{1, 3, 2}}) {
    const Estimate e = arx(y, u, s);
    const auto ref = brute_force_ls(y, u, s.na, s.nb, s.nk);
    for (int i = 0; i < s.na; ++i) CHECK(e.a[i + 1] == Approx(ref[i]).epsilon(1e-9));
    for (int j = 0; j < s.nb; ++j) CHECK(e.b[j] == Approx(ref[s.na + j]).epsilon(1e-9));
  }
  // Covariance: the true parameters lie within 4 standard errors (white equation error, so
  // the ARX model is the true structure).
  const Estimate e = arx(y, u, Structure{3, 3, 1});
  REQUIRE(e.covariance.rows() == 6);
  const std::vector<double> truth{-1.2, 0.5, -0.1, 0.4, -0.2, 0.3};
  for (int k = 0; k < 6; ++k) {
    const double est = k < 3 ? e.a[k + 1] : e.b[k - 3];
    CHECK(std::abs(est - truth[k]) < 4.0 * std::sqrt(e.covariance(k, k)));
  }
  CHECK(e.noise_variance == Approx(0.09).epsilon(0.1));
}

TEST_CASE("ARX warns when the regressor is ill-conditioned", "[arx]") {
  const Eigen::VectorXd u = Eigen::VectorXd::Ones(300);  // a constant input excites nothing
  const Eigen::VectorXd y = diff_eq({1.0, -0.5}, {1.0}, 1, u);
  const Estimate e = arx(y, u, Structure{2, 3, 1});
  CHECK_FALSE(e.warnings.empty());
}

TEST_CASE("ARX order search picks the true order on simulated data", "[arx][search]") {
  const std::vector<double> a{1.0, -1.3, 0.42}, b{0.8, 0.4};  // poles 0.6, 0.7
  const Eigen::VectorXd u = rbs(3000, 11, 3);
  const Eigen::VectorXd v = white(3000, 12, 0.1);
  const Eigen::VectorXd y = diff_eq(a, b, 1, u, &v);
  const Eigen::VectorXd uv = rbs(1500, 13, 3);
  const Eigen::VectorXd vv = white(1500, 14, 0.1);
  const Eigen::VectorXd yv = diff_eq(a, b, 1, uv, &vv);
  OrderRange r;  // na 1..4, nb 1..4, nk 1..3
  for (auto crit : {Criterion::kMdl, Criterion::kAic}) {
    const OrderSearch s = arx_order_search(y, u, yv, uv, r, crit);
    CHECK(s.scores.size() == 48);
    CHECK(s.best.na == 2);
    CHECK(s.best.nb == 2);
    CHECK(s.best.nk == 1);
  }
  // With nk = 2 in the data the search finds the delay.
  const Eigen::VectorXd y2 = diff_eq(a, b, 2, u, &v);
  const Eigen::VectorXd yv2 = diff_eq(a, b, 2, uv, &vv);
  const OrderSearch s2 = arx_order_search(y2, u, yv2, uv, r, Criterion::kMdl);
  CHECK(s2.best.nk == 2);
  CHECK(s2.best.na == 2);
  CHECK(s2.best.nb == 2);
}

TEST_CASE("quantized position: ARX on increments is biased, OE and IV recover the poles",
          "[arx][oe][iv][quantization]") {
  // Type-1 finger: increments dy = B/A u with poles 0.8 and 0.5 (Ts = 10 ms), position the
  // running sum of dy, measured by a 250-count encoder: 1.44 deg per count.
  const std::vector<double> a{1.0, -1.3, 0.4}, b{0.006, 0.004};  // dc gain 0.1 deg/sample/%
  digitus::controller::Poly ap(3);
  ap << a[0], a[1], a[2];
  const auto true_poles = digitus::controller::roots(ap);
  const Eigen::Index n = 6000;
  const Eigen::VectorXd u = 20.0 * rbs(n, 21, 8);  // +-20 % duty PRBS-like input
  const Eigen::VectorXd dy = diff_eq(a, b, 1, u);
  const double q = 360.0 / 250.0;
  Eigen::VectorXd pos(n + 1);
  pos[0] = 0.37;  // arbitrary start within a count
  for (Eigen::Index k = 0; k < n; ++k) pos[k + 1] = pos[k] + dy[k];
  Eigen::VectorXd meas(n + 1);
  for (Eigen::Index k = 0; k <= n; ++k) meas[k] = q * std::floor(pos[k] / q);
  const Eigen::VectorXd y = meas.tail(n) - meas.head(n);  // measured increments
  const Structure s{2, 2, 1};
  const Estimate e_arx = arx(y, u, s);
  const Estimate e_oe = oe(y, u, s);
  const Estimate e_iv = iv(y, u, s);
  const double err_arx = pole_error(poles(e_arx), true_poles);
  const double err_oe = pole_error(poles(e_oe), true_poles);
  const double err_iv = pole_error(poles(e_iv), true_poles);
  INFO("pole errors: arx " << err_arx << " oe " << err_oe << " iv " << err_iv);
  // Stated tolerance 0.05 on the pole positions (ARX is off by about 0.29 here).
  CHECK(err_arx > 0.2);   // biased
  CHECK(err_oe < 0.05);
  CHECK(err_iv < 0.05);
  // ... while ARX's one-step-ahead fit still looks acceptable.
  CHECK(fit_percent(y, predict_one_step(e_arx, y, u)) > 30.0);
}

TEST_CASE("OE recovers an output-error system with white measurement noise", "[oe]") {
  const std::vector<double> f{1.0, -1.5, 0.7}, b{1.0, 0.5};
  const Eigen::VectorXd u = rbs(4000, 31, 2);
  const Eigen::VectorXd x = diff_eq(f, b, 1, u);
  const Eigen::VectorXd y = x + white(4000, 32, 1.0);
  const Estimate e = oe(y, u, Structure{2, 2, 1});
  CHECK(e.a[1] == Approx(-1.5).margin(0.01));
  CHECK(e.a[2] == Approx(0.7).margin(0.01));
  CHECK(e.b[0] == Approx(1.0).margin(0.05));
  CHECK(e.b[1] == Approx(0.5).margin(0.05));
  CHECK(digitus::controller::is_stable(e.a));
  // The optimum: the simulation error is the measurement noise.
  CHECK(e.noise_variance == Approx(1.0).epsilon(0.06));
}

TEST_CASE("PEM recovers an ARMAX system", "[pem]") {
  // A y = B u + C e with C = 1 + 0.6 z^-1.
  const std::vector<double> a{1.0, -1.5, 0.7}, b{1.0, 0.5};
  const Eigen::Index n = 6000;
  const Eigen::VectorXd u = rbs(n, 41, 2);
  const Eigen::VectorXd e = white(n, 42, 0.5);
  Eigen::VectorXd ce(n);
  for (Eigen::Index k = 0; k < n; ++k) ce[k] = e[k] + (k ? 0.6 * e[k - 1] : 0.0);
  const Eigen::VectorXd y = diff_eq(a, b, 1, u, &ce);
  const Estimate m = pem_armax(y, u, Structure{2, 2, 1}, 1);
  CHECK(m.a[1] == Approx(-1.5).margin(0.02));
  CHECK(m.a[2] == Approx(0.7).margin(0.02));
  CHECK(m.b[0] == Approx(1.0).margin(0.05));
  CHECK(m.b[1] == Approx(0.5).margin(0.08));
  REQUIRE(m.c.size() == 2);
  CHECK(m.c[1] == Approx(0.6).margin(0.05));
  CHECK(m.noise_variance == Approx(0.25).epsilon(0.06));
}

TEST_CASE("N4SID recovers the poles of known 2nd- and 3rd-order systems (noise-free)",
          "[n4sid]") {
  SECTION("second order, nk = 1") {
    const std::vector<double> a{1.0, -1.5, 0.7}, b{1.0, 0.5};
    const Eigen::VectorXd u = rbs(2000, 51);
    const Eigen::VectorXd y = diff_eq(a, b, 1, u);
    N4sidOptions o;
    o.order = 2;
    const Estimate e = n4sid(y, u, 1, o);
    REQUIRE(e.a.size() == 3);
    CHECK(e.a[1] == Approx(-1.5).margin(1e-7));
    CHECK(e.a[2] == Approx(0.7).margin(1e-7));
    CHECK(e.b[0] == Approx(1.0).margin(1e-6));
    CHECK(e.b[1] == Approx(0.5).margin(1e-6));
    // Automatic order from the singular values.
    const Estimate f = n4sid(y, u, 1, N4sidOptions{});
    CHECK(f.a.size() == 3);
  }
  SECTION("third order with complex poles, nk = 2") {
    // Poles 0.9 and 0.5 +- 0.3j: A = (1 - 0.9 z^-1)(1 - z^-1 + 0.34 z^-2).
    const std::vector<double> a{1.0, -1.9, 1.24, -0.306}, b{0.5, -0.2, 0.1};
    const Eigen::VectorXd u = rbs(3000, 52);
    const Eigen::VectorXd y = diff_eq(a, b, 2, u);
    const Estimate e = n4sid(y, u, 2, N4sidOptions{});  // automatic order
    const std::vector<std::complex<double>> truth{{0.9, 0.0}, {0.5, 0.3}, {0.5, -0.3}};
    CHECK(pole_error(poles(e), truth) < 1e-6);
    CHECK(e.nk == 2);
    REQUIRE(e.b.size() == 3);
    CHECK(e.b[0] == Approx(0.5).margin(1e-6));
    CHECK(e.b[2] == Approx(0.1).margin(1e-6));
  }
}

TEST_CASE("ss_to_tf matches a hand-computed transfer function", "[n4sid]") {
  // Controllable canonical form of (z + 0.5) / (z^2 - 1.5 z + 0.7).
  Eigen::MatrixXd A(2, 2);
  A << 1.5, -0.7, 1.0, 0.0;
  Eigen::VectorXd B(2);
  B << 1.0, 0.0;
  Eigen::RowVectorXd C(2);
  C << 1.0, 0.5;
  const auto [den, num] = ss_to_tf(A, B, C);
  CHECK(den[1] == Approx(-1.5));
  CHECK(den[2] == Approx(0.7));
  CHECK(num[0] == Approx(0.0).margin(1e-12));
  CHECK(num[1] == Approx(1.0));
  CHECK(num[2] == Approx(0.5));
}

TEST_CASE("Box-Jenkins recovers the polynomials of a known BJ system", "[bj]") {
  // y = B/F u + C/D e: F = 1 - 1.5 z^-1 + 0.7 z^-2, B = 1 + 0.5 z^-1 (nk = 1),
  // C = 1 + 0.5 z^-1, D = 1 - 0.85 z^-1 (coloured noise an OE or ARMAX model cannot describe).
  const std::vector<double> f{1.0, -1.5, 0.7}, b{1.0, 0.5}, c{1.0, 0.5}, d{1.0, -0.85};
  const Eigen::Index n = 8000;
  const Eigen::VectorXd u = rbs(n, 61, 2);
  const Eigen::VectorXd e = white(n, 62, 0.3);
  const Eigen::VectorXd v = diff_eq(d, c, 0, e);  // C/D e, written out
  const Eigen::VectorXd y = diff_eq(f, b, 1, u) + v;
  const Estimate m = box_jenkins(y, u, Structure{2, 2, 1}, 1, 1);
  REQUIRE(m.covariance.rows() == 6);
  REQUIRE(m.d.size() == 2);
  // [f1 f2 b0 b1 c1 d1]; c is stored as C F, so C's coefficient is c[1] - f1.
  const std::vector<double> truth{-1.5, 0.7, 1.0, 0.5, 0.5, -0.85};
  const std::vector<double> est{m.a[1], m.a[2], m.b[0], m.b[1], m.c[1] - m.a[1], m.d[1]};
  for (int k = 0; k < 6; ++k) {
    const double se = std::sqrt(m.covariance(k, k));
    INFO("parameter " << k << ": " << est[k] << " (true " << truth[k] << ", se " << se << ")");
    CHECK(se < 0.05);
    CHECK(std::abs(est[k] - truth[k]) < 4.0 * se);
  }
  // C F equals the product of the estimated C and F: C F's last coefficient is c1 f2.
  REQUIRE(m.c.size() == 4);
  CHECK(m.c[3] == Approx((m.c[1] - m.a[1]) * m.a[2]).margin(1e-12));
  // The optimum's residual is the innovation: variance 0.09.
  CHECK(m.noise_variance == Approx(0.09).epsilon(0.05));
  // The one-step predictor e = D/C (y - B/F u) whitens the output error.
  const Eigen::VectorXd pred = predict_one_step(m, y, u);
  const ResidualAnalysis ra = analyse_residuals(y - pred, u);
  CHECK(ra.whiteness_ok);
}

TEST_CASE("the fit from an estimated initial state removes a known initial transient", "[x0]") {
  // A system started from a non-zero state: the zero-state simulation misses the free
  // response, the estimated initial state recovers it exactly (noise-free).
  const std::vector<double> a{1.0, -1.5, 0.7}, b{1.0, 0.5};
  const Eigen::VectorXd u = rbs(300, 71);
  Eigen::VectorXd y(300);
  double y1 = 40.0, y2 = -25.0, u1 = 0.0, u2 = 0.0;  // state before t = 0
  for (Eigen::Index t = 0; t < 300; ++t) {
    const double yt = 1.5 * y1 - 0.7 * y2 + 1.0 * u1 + 0.5 * u2;
    y[t] = yt;
    y2 = y1;
    y1 = yt;
    u2 = u1;
    u1 = u[t];
  }
  Estimate m;
  m.a = Poly(3);
  m.a << 1.0, -1.5, 0.7;
  m.b = Poly(2);
  m.b << 1.0, 0.5;
  m.nk = 1;
  const double zero_state = fit_percent(y, simulate(m, u));
  const double best_state = fit_percent(y, simulate_estimated_x0(m, y, u));
  CHECK(zero_state < 90.0);
  CHECK(best_state == Approx(100.0).margin(1e-6));
}

TEST_CASE("ARX equals GNU Octave's arx on the real DC motor", "[arx][real]") {
  const std::string path = test::dcmotor_recording_or_skip();
  if (path.empty()) return;
  const auto [id_raw, val_raw] = split(read_csv(path), 2.0 / 3.0);
  const Dataset id = detrend(id_raw);
  // Octave 7.3 / octave-control 3.4, arx(dat, 'na', 2, 'nb', 2) on the detrended first 2/3:
  // tests/ident/reference/octave_dcmotor.m (its one sample of delay is --nk 1 here).
  const std::vector<double> theta_octave{-0.62531394800809115, 0.015673856064038955,
                                         12.737613956744973, 49.912280703741885};
  const Estimate e = arx(id.y, id.u, Structure{2, 2, 1});
  const std::vector<double> theta{e.a[1], e.a[2], e.b[0], e.b[1]};
  double diff = 0.0, norm = 0.0;
  for (std::size_t k = 0; k < theta.size(); ++k) {
    diff += (theta[k] - theta_octave[k]) * (theta[k] - theta_octave[k]);
    norm += theta_octave[k] * theta_octave[k];
    CHECK(theta[k] == Approx(theta_octave[k]).epsilon(1e-10));
  }
  CHECK(std::sqrt(diff / norm) < 1e-13);  // relative, over the parameter vector
}
