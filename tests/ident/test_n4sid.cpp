// Subspace identification against independent computations: poles of known noisy systems
// within a tolerance from the Cramér–Rao bound (computed here from the true system), GNU
// Octave's n4sid poles on the real DC motor, and the errors the issue asks for.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <string>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"
#include "digitus/ident/dataset.hpp"
#include "digitus/ident/evaluate.hpp"
#include "digitus/ident/identify.hpp"
#include "digitus/ident/methods.hpp"
#include "helpers.hpp"

using namespace digitus::ident;
using digitus::ident::test::diff_eq;
using digitus::ident::test::rbs;
using digitus::ident::test::white;
using cd = std::complex<double>;

namespace {

// Poles of z^n + f1 z^(n-1) + ... + fn written out: Durand–Kerner iteration (independent of
// the library's companion-matrix roots).
std::vector<cd> poles_of(const std::vector<double>& f) {
  const int n = static_cast<int>(f.size()) - 1;
  std::vector<cd> z(n);
  for (int k = 0; k < n; ++k) z[k] = std::pow(cd(0.4, 0.9), k);
  auto eval = [&](cd x) {
    cd acc = 1.0;
    for (int i = 1; i <= n; ++i) acc = acc * x + f[i];
    return acc;
  };
  for (int it = 0; it < 500; ++it) {
    for (int k = 0; k < n; ++k) {
      cd den = 1.0;
      for (int m = 0; m < n; ++m) {
        if (m != k) den *= z[k] - z[m];
      }
      z[k] -= eval(z[k]) / den;
    }
  }
  return z;
}

// Cramér–Rao standard deviation of each pole of the output-error system y = B/F u + e, e white
// with variance s2 (Ljung 1999, eq. 9.29: P = s2 [sum psi psi^T]^-1 with psi the gradient of
// the noise-free output with respect to [f1..fn, b0..]), mapped to the poles by the first-order
// sensitivity dp/df_i = -p^(n-i) / F'(p). Everything from the true system and the input.
std::vector<double> pole_sd(const std::vector<double>& f, const std::vector<double>& b, int nk,
                            const Eigen::VectorXd& u, double s2) {
  const int n = static_cast<int>(f.size()) - 1, nb = static_cast<int>(b.size());
  const Eigen::VectorXd x = diff_eq(f, b, nk, u);
  const Eigen::VectorXd xf = diff_eq(f, {1.0}, 0, x);   // x / F
  const Eigen::VectorXd uf = diff_eq(f, {1.0}, nk, u);  // z^-nk u / F
  const Eigen::Index len = u.size();
  const int p = n + nb;
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd psi(p);
  for (Eigen::Index t = 0; t < len; ++t) {
    for (int i = 1; i <= n; ++i) psi[i - 1] = t >= i ? -xf[t - i] : 0.0;
    for (int j = 0; j < nb; ++j) psi[n + j] = t >= j ? uf[t - j] : 0.0;
    info += psi * psi.transpose();
  }
  const Eigen::MatrixXd cov = s2 * info.inverse();
  std::vector<double> sd;
  for (const cd& z : poles_of(f)) {
    cd dfz = 0.0;  // F'(z)
    for (int i = 0; i < n; ++i) dfz += static_cast<double>(n - i) * (i ? f[i] : 1.0) * std::pow(z, n - i - 1);
    Eigen::VectorXcd g(n);
    for (int i = 1; i <= n; ++i) g[i - 1] = -std::pow(z, n - i) / dfz;
    const cd v = g.conjugate().dot(cov.topLeftCorner(n, n).cast<cd>() * g);
    sd.push_back(std::sqrt(std::abs(v)));
  }
  return sd;
}

struct KnownSystem {
  const char* name;
  std::vector<double> f, b;
};

}  // namespace

TEST_CASE("N4SID, MOESP and CVA recover the poles of noisy known systems of order 1-4 within "
          "four Cramér–Rao standard deviations", "[n4sid][noise]") {
  const std::vector<double> f4a{1.0, -1.7, 0.8125}, f4b{1.0, -0.4, 0.4};
  std::vector<double> f4(5, 0.0);
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) f4[i + k] += f4a[i] * f4b[k];
  }
  const std::vector<KnownSystem> systems = {
      {"order 1, pole 0.8", {1.0, -0.8}, {0.5}},
      {"order 2, poles 0.7 +- 0.3j", {1.0, -1.4, 0.58}, {1.0, 0.5}},
      {"order 3, poles 0.9, 0.5 +- 0.3j", {1.0, -1.9, 1.24, -0.306}, {0.5, -0.2, 0.1}},
      {"order 4, poles 0.85 +- 0.3j, 0.2 +- 0.6j", f4, {1.0, 0.3, -0.2, 0.1}},
  };
  const Eigen::Index len = 4000;
  unsigned seed = 100;
  for (const auto& sys : systems) {
    const int n = static_cast<int>(sys.f.size()) - 1;
    const Eigen::VectorXd u = rbs(len, seed++, 1);
    const Eigen::VectorXd x = diff_eq(sys.f, sys.b, 1, u);
    const double sigma = 0.2 * std::sqrt(x.squaredNorm() / static_cast<double>(len));
    const Eigen::VectorXd y = x + white(len, seed++, sigma);
    const std::vector<cd> truth = poles_of(sys.f);
    const std::vector<double> sd = pole_sd(sys.f, sys.b, 1, u, sigma * sigma);
    for (const auto w : {SubspaceWeighting::kN4sid, SubspaceWeighting::kMoesp,
                         SubspaceWeighting::kCva}) {
      INFO(sys.name << ", weighting " << to_string(w));
      N4sidOptions o;
      o.order = n;
      o.weighting = w;
      const Estimate e = n4sid(y, u, 1, o);
      REQUIRE(e.a.size() == n + 1);
      CHECK_FALSE(e.subspace.stabilised);
      const auto est = digitus::controller::roots(e.a);
      for (std::size_t k = 0; k < truth.size(); ++k) {
        double err = 1e9;
        for (const auto& z : est) err = std::min(err, std::abs(z - truth[k]));
        INFO("pole " << truth[k] << ": error " << err << ", CRB sd " << sd[k] << ", horizon "
                     << e.subspace.horizon);
        CHECK(sd[k] < 0.05);  // the tolerance is a real constraint, not a free pass
        CHECK(err < 4.0 * sd[k]);  // measured: 0.3-2.1 sd (seeded)
      }
    }
  }
}

TEST_CASE("the automatic order is the number of poles of a noisy known system", "[n4sid]") {
  const std::vector<double> f{1.0, -1.9, 1.24, -0.306}, b{0.5, -0.2, 0.1};
  const Eigen::VectorXd u = rbs(4000, 7, 2);
  const Eigen::VectorXd y = diff_eq(f, b, 1, u) + white(4000, 8, 0.01);
  for (const auto w : {SubspaceWeighting::kMoesp, SubspaceWeighting::kCva}) {
    N4sidOptions o;
    o.weighting = w;
    const Estimate e = n4sid(y, u, 1, o);
    INFO(to_string(w));
    CHECK(e.subspace.order == 3);
    CHECK(e.subspace.order_choice != "given");
  }
}

TEST_CASE("N4SID with feedthrough recovers D of a known system", "[n4sid]") {
  // y = (0.7 + z^-1 0.4 ...) : D = 0.7 plus 1 / (1 - 0.6 z^-1) z^-1, i.e. b = [0.7, 0.58]
  // with nk = 0: B(z^-1) = D (1 - 0.6 z^-1) + z^-1 = 0.7 + 0.58 z^-1.
  const Eigen::VectorXd u = rbs(3000, 9);
  const Eigen::VectorXd y = diff_eq({1.0, -0.6}, {0.7, 0.58}, 0, u);
  N4sidOptions o;
  o.order = 1;
  o.feedthrough = true;
  const Estimate e = n4sid(y, u, 0, o);
  REQUIRE(e.b.size() == 2);
  CHECK(e.nk == 0);
  CHECK(e.a[1] == Approx(-0.6).margin(1e-8));
  CHECK(e.b[0] == Approx(0.7).margin(1e-8));
  CHECK(e.b[1] == Approx(0.58).margin(1e-8));
  // Without feedthrough the same data cannot be fitted exactly.
  N4sidOptions strict = o;
  strict.feedthrough = false;
  CHECK_THROWS_AS(n4sid(y, u, 0, strict), digitus::ConfigError);
}

TEST_CASE("an unstable subspace A is stabilised and the estimate says so", "[n4sid]") {
  // An unstable plant (pole 1.05) identified from a short record: the raw A is unstable, the
  // stabilised one is inside the unit circle (Maciejowski 1995), and the warning names it.
  const Eigen::VectorXd u = rbs(400, 10);
  const Eigen::VectorXd y = diff_eq({1.0, -1.05}, {0.1}, 1, u) + white(400, 11, 0.01);
  N4sidOptions o;
  o.order = 1;
  o.horizon = 4;
  const Estimate e = n4sid(y, u, 1, o);
  CHECK(e.subspace.stabilised);
  CHECK(e.subspace.max_pole_modulus_before > 1.0);
  CHECK(digitus::controller::is_stable(e.a));
  REQUIRE_FALSE(e.warnings.empty());
  CHECK_THAT(e.warnings.front(), Catch::Matchers::Contains("Maciejowski"));
  o.stabilise = false;
  const Estimate raw = n4sid(y, u, 1, o);
  CHECK_FALSE(digitus::controller::is_stable(raw.a));
  CHECK(std::abs(raw.a[1] + 1.05) < 0.01);
}

TEST_CASE("N4SID rejects bad input with a clear error", "[n4sid][errors]") {
  const Eigen::VectorXd u = rbs(500, 12);
  const Eigen::VectorXd y = diff_eq({1.0, -0.5}, {1.0}, 1, u);
  N4sidOptions o;
  o.order = 2;
  SECTION("constant input") {
    CHECK_THROWS_WITH(n4sid(y, Eigen::VectorXd::Constant(500, 3.0), 1, o),
                      Catch::Matchers::Contains("input is constant"));
    CHECK_THROWS_AS(n4sid(y, Eigen::VectorXd::Constant(500, 3.0), 1, o), digitus::DataError);
  }
  SECTION("horizon too small") {
    o.horizon = 2;
    CHECK_THROWS_AS(n4sid(y, u, 1, o), digitus::ConfigError);
    CHECK_THROWS_WITH(n4sid(y, u, 1, o), Catch::Matchers::Contains("horizon 2"));
  }
  SECTION("order too large for the data") {
    o.order = 40;
    CHECK_THROWS_AS(n4sid(y.head(120), u.head(120), 1, o), digitus::DataError);
    CHECK_THROWS_WITH(n4sid(y.head(120), u.head(120), 1, o),
                      Catch::Matchers::Contains("too few"));
  }
  SECTION("an input that is not persistently exciting") {
    Eigen::VectorXd s(500);
    for (Eigen::Index k = 0; k < 500; ++k) s[k] = std::sin(0.3 * static_cast<double>(k));
    CHECK_THROWS_WITH(n4sid(y, s, 1, o), Catch::Matchers::Contains("persistently exciting"));
  }
}

TEST_CASE("MOESP reproduces GNU Octave's n4sid poles on the real DC motor", "[n4sid][real]") {
  const std::string path = test::dcmotor_recording_or_skip();
  if (path.empty()) return;
  const auto [id_raw, val_raw] = split(read_csv(path), 2.0 / 3.0);
  const Dataset id = detrend(id_raw);
  // Octave 7.3 / octave-control 3.4 (SLICOT), n4sid(dat, n) at its default horizon 2n:
  // tests/ident/reference/octave_dcmotor.m.
  const std::vector<std::vector<double>> octave = {
      {0.780083413568705},
      {0.0973545293659927, 0.581083642323031},
      {0.108508810769347, 0.571977468137478, 0.858688316169287},
      {-0.973633345623539, 0.0975988395876051, 0.578792147946785, 0.884028601859773}};
  for (int n = 1; n <= 4; ++n) {
    N4sidOptions o;
    o.order = n;
    o.horizon = 2 * n;
    o.weighting = SubspaceWeighting::kMoesp;
    const Estimate e = n4sid(id.y, id.u, 1, o);
    std::vector<double> p;
    for (const auto& z : digitus::controller::roots(e.a)) {
      CHECK(std::abs(z.imag()) < 1e-12);
      p.push_back(z.real());
    }
    std::sort(p.begin(), p.end());
    REQUIRE(p.size() == octave[n - 1].size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      INFO("order " << n << " pole " << k);
      CHECK(p[k] == Approx(octave[n - 1][k]).epsilon(1e-9));
    }
  }
  // The unweighted projection (W2 = I, the project's former step) does not: the cause.
  N4sidOptions o;
  o.order = 1;
  o.horizon = 2;
  o.weighting = SubspaceWeighting::kN4sid;
  const auto z = digitus::controller::roots(n4sid(id.y, id.u, 1, o).a);
  CHECK(std::abs(z[0].real() - octave[0][0]) > 1e-3);
}

TEST_CASE("on the real DC motor at order 1 N4SID fits the validation data at least as well as "
          "Octave (80.7 %)", "[n4sid][real]") {
  const std::string path = test::dcmotor_recording_or_skip();
  if (path.empty()) return;
  const auto [id, val] = split(read_csv(path), 2.0 / 3.0);
  Options opt;
  opt.methods = {"n4sid"};
  opt.structure = Structure{1, 1, 1};
  opt.x0_estimate = true;
  for (const auto w : {SubspaceWeighting::kMoesp, SubspaceWeighting::kCva,
                       SubspaceWeighting::kN4sid}) {
    opt.n4sid_weighting = w;
    const Report r = identify_all(id, val, opt);
    const MethodReport& m = r.models.at(0);
    INFO(to_string(w) << ": horizon " << m.estimate.subspace.horizon << ", fit " << m.fit_val
                      << " %, from the best x0 " << m.fit_val_x0 << " %");
    // Octave: 80.26 % from a zero state, 80.77 % from its best state (the 80.7 %).
    CHECK(m.fit_val >= 80.7);
    CHECK(m.fit_val_x0 >= 80.7);
    CHECK(m.fit_val_x0 >= m.fit_val - 1e-9);  // the best x0 includes x0 = 0
  }
}

TEST_CASE("the automatic horizon is the given horizon with the least simulation error",
          "[n4sid][horizon]") {
  // Independent of the search's shortcuts (shared lagged products, normal equations): every
  // horizon run on its own, scored by the fit from the best initial state on the same data.
  const std::vector<double> f{1.0, -1.4, 0.58}, b{1.0, 0.5};
  const Eigen::VectorXd u = rbs(3000, 21, 3);
  const Eigen::VectorXd y = diff_eq(f, b, 1, u) + white(3000, 22, 0.5);
  N4sidOptions o;
  o.order = 2;
  const Estimate automatic = n4sid(y, u, 1, o);
  REQUIRE(automatic.subspace.horizon_scores.size() == 10);  // 3..12
  double best = 1e300;
  int best_i = 0;
  Estimate at_best;
  for (int i = 3; i <= 12; ++i) {
    o.horizon = i;
    const Estimate e = n4sid(y, u, 1, o);
    const double rss = (y - simulate_estimated_x0(e, y, u)).squaredNorm();
    if (rss < best) {
      best = rss;
      best_i = i;
      at_best = e;
    }
  }
  CHECK(automatic.subspace.horizon == best_i);
  for (Eigen::Index k = 0; k < automatic.a.size(); ++k) {
    CHECK(automatic.a[k] == Approx(at_best.a[k]).margin(1e-12));
  }
  for (Eigen::Index k = 0; k < automatic.b.size(); ++k) {
    CHECK(automatic.b[k] == Approx(at_best.b[k]).margin(1e-10));
  }
}
