// Excitation signals, CSV reading and its documented errors, preprocessing, fit %.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/ident/dataset.hpp"
#include "digitus/ident/evaluate.hpp"
#include "digitus/ident/excitation.hpp"

using namespace digitus::ident;

namespace {

std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_ident_" + name + ".csv";
  std::ofstream(path) << text;
  return path;
}

// Runs read_csv and returns the DataError message ("" if it did not throw).
std::string csv_error(const std::string& name, const std::string& text) {
  try {
    (void)read_csv(write_tmp(name, text));
  } catch (const digitus::DataError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("PRBS from the LFSR has maximum length for every register length", "[excitation]") {
  for (int n = 2; n <= 14; ++n) {
    PrbsOptions o;
    o.register_length = n;
    o.low = 0.0;
    o.high = 1.0;
    const int period = (1 << n) - 1;
    const auto s = prbs(o, 2 * period);
    // Brute force: the smallest shift p with s(k + p) = s(k) for all k is the period.
    int found = 0;
    for (int p = 1; p <= period && !found; ++p) {
      bool same = true;
      for (int k = 0; k + p < 2 * period && same; ++k) same = s[k] == s[k + p];
      if (same) found = p;
    }
    INFO("register length " << n);
    CHECK(found == period);
    // A maximum-length sequence has 2^(n-1) ones per period.
    int ones = 0;
    for (int k = 0; k < period; ++k) ones += s[k] > 0.5;
    CHECK(ones == (1 << (n - 1)));
  }
}

TEST_CASE("PRBS holds each bit for the clock period and uses the given levels", "[excitation]") {
  PrbsOptions o;
  o.register_length = 7;
  o.clock_period = 5;
  const auto s = prbs(o, 500);
  for (int k = 0; k < 500; ++k) {
    CHECK((s[k] == 20.0 || s[k] == -20.0));
    if (k % 5 != 0) CHECK(s[k] == s[k - 1]);
  }
  o.register_length = 1;
  CHECK_THROWS_AS(prbs(o, 10), digitus::ConfigError);
}

TEST_CASE("multilevel signal is seeded and uses the paper's 10 % grid", "[excitation]") {
  MultilevelOptions o;
  o.levels = level_grid(-20, 20, 10);
  REQUIRE(o.levels.size() == 5);
  o.clock_period = 3;
  o.seed = 42;
  const auto a = multilevel(o, 3000), b = multilevel(o, 3000);
  CHECK(a == b);
  std::set<double> seen(a.begin(), a.end());
  CHECK(seen == std::set<double>{-20, -10, 0, 10, 20});
}

TEST_CASE("read_csv reads t,u,y and named columns", "[csv]") {
  const auto p = write_tmp("ok", "t,u,y\n0,1,2\n0.01,3,4\n0.02,5,6\n");
  const Dataset d = read_csv(p);
  REQUIRE(d.size() == 3);
  CHECK(d.ts == Approx(0.01));
  CHECK(d.u[2] == 5);
  CHECK(d.y[1] == 4);
  const auto q = write_tmp("named", "time_s,pos_deg,duty\n0,10,1\n0.5,11,-1\n1.0,12,1\n");
  const Dataset e = read_csv(q, CsvColumns{"time_s", "duty", "pos_deg"});
  CHECK(e.ts == Approx(0.5));
  CHECK(e.y[2] == 12);
  CHECK(e.u[1] == -1);
}

TEST_CASE("malformed CSVs give the documented errors with line and column", "[csv]") {
  using Catch::Matchers::Contains;
  CHECK_THAT(csv_error("nocol", "t,u,x\n0,1,2\n1,1,2\n"), Contains(":1:") && Contains("'y'"));
  CHECK_THAT(csv_error("short", "t,u,y\n0,1,2\n1,1\n"),
             Contains(":3:") && Contains("missing field") && Contains("'y'"));
  CHECK_THAT(csv_error("text", "t,u,y\n0,1,2\n1,abc,2\n"),
             Contains(":3:") && Contains("'u'") && Contains("not a number"));
  CHECK_THAT(csv_error("nan", "t,u,y\n0,1,2\n1,1,nan\n"), Contains(":3:") && Contains("NaN"));
  CHECK_THAT(csv_error("empty", "t,u,y\n0,1,2\n1,,2\n"), Contains(":3:") && Contains("empty"));
  CHECK_THAT(csv_error("back", "t,u,y\n0,1,2\n1,1,2\n1,1,2\n"),
             Contains(":4:") && Contains("not greater"));
  CHECK_THAT(csv_error("uneven", "t,u,y\n0,1,2\n1,1,2\n2,1,2\n3.5,1,2\n"),
             Contains(":5:") && Contains("uneven"));
  CHECK_THROWS_AS(read_csv("/nonexistent/dir/x.csv"), digitus::FileError);
}

TEST_CASE("difference, detrend, split, lowpass and decimate", "[preprocess]") {
  Dataset d;
  d.ts = 0.1;
  d.u = Eigen::VectorXd::LinSpaced(10, 0, 9);
  d.y = d.u.array().square();  // y = k^2
  const Dataset inc = difference(d);
  REQUIRE(inc.size() == 9);
  for (int k = 0; k < 9; ++k) {
    CHECK(inc.y[k] == Approx(2.0 * (k + 1) - 1.0));  // (k+1)^2 - k^2
    CHECK(inc.u[k] == d.u[k + 1]);
  }
  CHECK(detrend(d).y.mean() == Approx(0.0).margin(1e-12));
  Dataset line = d;
  line.y = 3.0 + 2.0 * d.u.array();
  CHECK(detrend(line, true).y.cwiseAbs().maxCoeff() == Approx(0.0).margin(1e-10));
  const auto [a, b] = split(d, 0.7);
  CHECK(a.size() == 7);
  CHECK(b.size() == 3);
  CHECK(b.y[0] == d.y[7]);
  // The low-pass keeps DC and removes the Nyquist oscillation.
  Dataset osc;
  osc.ts = 0.01;
  osc.u = Eigen::VectorXd::Constant(400, 2.0);
  osc.y.resize(400);
  for (int k = 0; k < 400; ++k) osc.y[k] = 1.0 + ((k % 2) ? 1.0 : -1.0);
  const Dataset f = lowpass(osc, 5.0);
  CHECK(f.u.cwiseAbs().maxCoeff() == Approx(2.0));
  CHECK(f.y.segment(100, 200).maxCoeff() == Approx(1.0).margin(1e-3));
  CHECK(decimate(osc, 4).size() == 100);
  CHECK(decimate(osc, 4).ts == Approx(0.04));
  CHECK_THROWS_AS(lowpass(osc, 60.0), digitus::ConfigError);
}

TEST_CASE("run_experiment logs y measured before u acts", "[experiment]") {
  // Plant y(t+1) = y(t) + u(t): an integrator under ZOH, natural delay nk = 1.
  double pos = 5.0;
  const Dataset d = run_experiment({1, 2, 3, 4}, 0.01, [&](double u) { return pos += u; }, 5.0);
  REQUIRE(d.size() == 4);
  CHECK(d.y[0] == 5);
  CHECK(d.y[1] == 6);
  CHECK(d.y[3] == 11);
}

TEST_CASE("fit % equals the NRMSE formula on a hand-computed case", "[fit]") {
  Eigen::VectorXd y(4), yh(4);
  y << 1, 2, 3, 4;
  yh << 1, 2, 3, 5;
  // ||y - yh|| = 1, ||y - mean|| = sqrt(2.25 + 0.25 + 0.25 + 2.25) = sqrt(5).
  CHECK(fit_percent(y, yh) == Approx(100.0 * (1.0 - 1.0 / std::sqrt(5.0))));
  CHECK(fit_percent(y, y) == Approx(100.0));
  CHECK(fit_percent(y, Eigen::VectorXd::Constant(4, 2.5)) == Approx(0.0).margin(1e-12));
  CHECK_THROWS_AS(fit_percent(Eigen::VectorXd::Ones(4), yh), digitus::DataError);
}

TEST_CASE("residual tests accept white noise and reject coloured noise", "[residuals]") {
  std::mt19937 g(7);
  std::normal_distribution<double> nd;
  Eigen::VectorXd e(4000), u(4000), c(4000);
  for (int k = 0; k < 4000; ++k) {
    e[k] = nd(g);
    u[k] = nd(g);
  }
  c[0] = e[0];
  for (int k = 1; k < 4000; ++k) c[k] = e[k] + 0.8 * e[k - 1];  // MA(1): r(1) = 0.8/1.64
  const auto w = analyse_residuals(e, u, 10);
  CHECK(w.autocorr[0] == Approx(1.0));
  CHECK(w.whiteness_ok);
  const auto m = analyse_residuals(c, u, 10);
  CHECK(m.autocorr[1] == Approx(0.8 / 1.64).margin(0.04));
  CHECK_FALSE(m.whiteness_ok);
}
