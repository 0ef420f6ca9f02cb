#include <catch2/catch.hpp>

#include "digitus/controller/metrics.hpp"

using namespace digitus::controller;

TEST_CASE("metrics of a hand-computed run", "[metrics]") {
  // Ts = 0.5; w steps 0 -> 2 at k = 2; y moves at k = 1 (lead 0.5 s) and overshoots to 3.
  const std::vector<double> w = {0, 0, 2, 2, 2};
  const std::vector<double> y = {0, 1.5, 1, 3, 2};
  const std::vector<double> u = {0, 1, -1, 0, 2};
  MetricsOptions opt;
  opt.move_threshold = 1.0;
  const RunMetrics m = compute_metrics(w, y, u, 0.5, 12.0, opt);
  // e = 0, -1.5, 1, -1, 0
  CHECK(m.iae == Approx(0.5 * 3.5));
  CHECK(m.ise == Approx(0.5 * (2.25 + 1 + 1)));
  CHECK(m.rmse == Approx(std::sqrt(4.25 / 5)));
  CHECK(m.max_abs_error == Approx(1.5));
  CHECK(m.effort_u2 == Approx(0.5 * (0 + 1 + 1 + 0 + 4)));
  CHECK(m.total_variation_du == Approx(1 + 2 + 1 + 2));
  CHECK(m.lead_s == Approx(0.5));
  CHECK(m.overshoot == Approx(50.0));
  CHECK(m.energy_j == 12.0);
}

TEST_CASE("metrics reject mismatched lengths", "[metrics]") {
  CHECK_THROWS(compute_metrics({1, 2}, {1}, {1, 2}, 0.1, 0));
}
