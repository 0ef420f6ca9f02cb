// The planner's windows feed the GPC as the paper does (§4.2: 20 future set points): with
// preview the finger starts moving before the set point does; without it, it cannot. The plant
// is the known CARIMA model itself (integrator + lag, ZOH), simulated by its difference
// equation; the window reaches the controller one tick late and is re-aligned.
#include <catch2/catch.hpp>

#include <vector>

#include "digitus/controller/carima.hpp"
#include "digitus/controller/gpc.hpp"
#include "digitus/trajectory/planner.hpp"
#include "digitus/trajectory/window_align.hpp"

using namespace digitus;
using namespace digitus::trajectory;

namespace {
constexpr double kTs = 0.01;
constexpr int kN = 21;

struct Run {
  std::vector<double> y, u, w;
};

// A_pos(z^-1) y(t) = B(z^-1) u(t - nk) (A_pos = A Delta: the integrator), from rest.
Run run(int preview, bool late_window) {
  const controller::CarimaModel m = controller::zoh_integrator_lag(5.0, 0.03, kTs);
  const controller::Poly a = m.position_a();
  controller::GpcParams gp;
  gp.preview = preview;
  controller::Gpc gpc(m, gp);
  gpc.reset(0.0, 0.0);
  const GraspLibrary lib = GraspLibrary::defaults();
  TrajectoryPlanner planner(lib, planner_config_for(lib));
  REQUIRE(planner.request("power", 2.5, FingerArray{}) == RequestStatus::kStarted);

  const int ticks = 500;
  Run r;
  std::vector<double> ys(static_cast<std::size_t>(ticks) + 10, 0.0), us(ys.size(), 0.0);
  double produced[kN], window[kN];
  for (int k = 0; k < ticks; ++k) {
    double y = 0.0;
    for (Eigen::Index i = 1; i < a.size(); ++i) {
      if (k - i >= 0) y -= a[i] * ys[static_cast<std::size_t>(k - i)];
    }
    for (Eigen::Index j = 0; j < m.b.size(); ++j) {
      const long idx = k - m.nk - j;
      if (idx >= 0) y += m.b[j] * us[static_cast<std::size_t>(idx)];
    }
    ys[static_cast<std::size_t>(k)] = y;
    const std::int64_t k0 = late_window ? k - 1 : k;  // the producer's tick
    REQUIRE(planner.window(1, k0, kTs, kN, produced).ok());
    const AlignStatus st = align_window(produced, kN, k0, k, window, kN, 3);
    REQUIRE(st.ok());
    double u = 0.0;
    (void)gpc.step(y, window, kN, u);
    us[static_cast<std::size_t>(k)] = u;
    r.y.push_back(y);
    r.u.push_back(u);
    r.w.push_back(window[0]);
  }
  return r;
}
}  // namespace

TEST_CASE("with the planner's preview the GPC moves the finger before the ramp starts",
          "[preview]") {
  const Run with = run(20, true);
  const Run without = run(0, true);
  const std::size_t start = 250;  // t = 2.5 s
  // No information, no action: before the ramp the set point is 0 and so is the input.
  for (std::size_t k = 0; k < start; ++k) REQUIRE(without.u[k] == Approx(0.0).margin(1e-12));
  // With 20 future set points the input rises within the last 20 ticks before the ramp...
  bool acted_early = false;
  for (std::size_t k = start - 20; k < start; ++k) acted_early = acted_early || with.u[k] > 0.1;
  CHECK(acted_early);
  for (std::size_t k = 0; k + 21 < start; ++k) CHECK(with.u[k] == Approx(0.0).margin(1e-12));
  // ...so the finger is already ahead at the ramp's start and tracks it more closely.
  CHECK(with.y[start + 1] > without.y[start + 1]);
  double err_with = 0.0, err_without = 0.0;
  for (std::size_t k = start; k < start + 150; ++k) {
    err_with += (with.y[k] - with.w[k]) * (with.y[k] - with.w[k]);
    err_without += (without.y[k] - without.w[k]) * (without.y[k] - without.w[k]);
  }
  CHECK(err_with < 0.5 * err_without);
  // Both reach the grasp's 100 deg.
  CHECK(with.y.back() == Approx(100.0).margin(1.0));
  CHECK(without.y.back() == Approx(100.0).margin(1.0));
}
