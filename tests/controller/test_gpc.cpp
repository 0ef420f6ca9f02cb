#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/controller/gpc.hpp"
#include "test_support.hpp"

using namespace digitus::controller;
using digitus::testing::PositionSim;
using digitus::testing::random_model;

namespace {

// Predicted outputs y(t+1..t+n2) of the position-form model for future increments x (held
// after Nu), continuing the recorded history. Independent of Gpc's G and F.
std::vector<double> predict(const CarimaModel& m, const std::vector<double>& u_hist,
                            const std::vector<double>& y_hist, const Eigen::VectorXd& x,
                            int n2) {
  PositionSim sim(m);
  sim.u = u_hist;
  sim.y = y_hist;
  double u = u_hist.back();
  for (int j = 0; j < n2; ++j) {
    if (j < x.size()) u += x[j];
    sim.u.push_back(u);  // u(t + j)
  }
  std::vector<double> out;
  for (int i = 1; i <= n2; ++i) out.push_back(sim.output_now());
  return out;
}

}  // namespace

TEST_CASE("unconstrained GPC increment equals a dense least-squares minimisation of J",
          "[gpc]") {
  std::mt19937 rng(20241016);
  for (int trial = 0; trial < 40; ++trial) {
    const bool integrating = trial % 2 == 0;
    const bool t_filter = trial % 3 == 0;
    const CarimaModel m = random_model(rng, integrating, t_filter);
    GpcParams p;  // the paper's N1 = 1, N2 = 50, Nu = 10, alpha = 0.8, lambda = 1
    p.u_min = -1e9;
    p.u_max = 1e9;
    p.preview = 20;
    Gpc gpc(m, p);
    gpc.reset(0.0, 0.0);

    // A random, exactly known history: the controller's outputs are overridden by random
    // inputs (set_applied_input), the plant is the model itself.
    std::normal_distribution<double> nd(0.0, 1.0);
    PositionSim plant(m);
    std::vector<double> w(21);
    for (int t = 0; t < 30; ++t) {
      const double y = plant.output_now();
      for (auto& v : w) v = nd(rng);
      double u = 0;
      (void)gpc.step(y, w.data(), static_cast<int>(w.size()), u);
      const double applied = nd(rng);
      gpc.set_applied_input(applied);
      plant.u.push_back(applied);
    }
    // The step under test.
    const double y = plant.output_now();
    for (auto& v : w) v = 5.0 * nd(rng);
    double u = 0;
    REQUIRE(gpc.step(y, w.data(), static_cast<int>(w.size()), u) == StepStatus::kOk);
    const double du_gpc = u - plant.u.back();

    // Independent: J(x) = alpha ||yhat(x) - w||^2 + lambda ||x||^2 with yhat affine in x;
    // build its matrix by simulating unit perturbations and solve the stacked LS by QR.
    std::vector<double> wref(p.n2);
    for (int i = 1; i <= p.n2; ++i) wref[i - 1] = w[std::min(i, 20)];
    const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(p.nu);
    const auto y0 = predict(m, plant.u, plant.y, x0, p.n2);
    Eigen::MatrixXd mat = Eigen::MatrixXd::Zero(p.n2 + p.nu, p.nu);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p.n2 + p.nu);
    for (int j = 0; j < p.nu; ++j) {
      Eigen::VectorXd ej = Eigen::VectorXd::Zero(p.nu);
      ej[j] = 1.0;
      const auto yj = predict(m, plant.u, plant.y, ej, p.n2);
      for (int i = 0; i < p.n2; ++i) mat(i, j) = std::sqrt(p.alpha) * (yj[i] - y0[i]);
      mat(p.n2 + j, j) = std::sqrt(p.lambda);
    }
    for (int i = 0; i < p.n2; ++i) rhs[i] = std::sqrt(p.alpha) * (wref[i] - y0[i]);
    const Eigen::VectorXd xs = mat.colPivHouseholderQr().solve(rhs);
    INFO("trial " << trial << " integrating " << integrating << " T " << t_filter << " nk "
                  << m.nk);
    CHECK(du_gpc == Approx(xs[0]).margin(1e-9 * (1 + std::abs(xs[0]))));
  }
}

TEST_CASE("GPC is offset-free under a constant load disturbance and model mismatch", "[gpc]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const CarimaModel model = random_model(rng, true, trial % 2 == 1);
    CarimaModel plant_model = model;
    plant_model.b *= 1.1;  // the real plant's gain is 10 % higher than the model's
    Gpc gpc(model, GpcParams{});
    gpc.reset(0, 0);
    PositionSim plant(plant_model);
    const double w = 10.0, load = 0.7;  // load enters as a constant input disturbance
    double y = 0, u = 0;
    for (int t = 0; t < 1500; ++t) {
      y = plant.output_now();
      (void)gpc.step(y, &w, 1, u);
      plant.u.push_back(u + (t > 300 ? load : 0.0));
    }
    INFO("trial " << trial);
    CHECK(y == Approx(w).margin(1e-6));
  }
}

TEST_CASE("preview of future set points shortens the lag on a ramp", "[gpc]") {
  // The paper's seed ramp on a finger-like model: K / (s (tau s + 1)), Ts = 10 ms.
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  auto run = [&](int preview, double& lead_samples) {
    GpcParams p;
    p.preview = preview;
    Gpc gpc(m, p);
    gpc.reset(0, 0);
    PositionSim plant(m);
    const int n = 800;
    std::vector<double> ref(n + 64);
    for (int k = 0; k < static_cast<int>(ref.size()); ++k) {
      const double t = k * 0.01;
      ref[k] = t < 2.5 ? 0 : t < 3.5 ? 100 * (t - 2.5) : 100;
    }
    double iae = 0;
    int first_move = -1;
    for (int k = 0; k < n; ++k) {
      const double y = plant.output_now();
      if (first_move < 0 && std::abs(y) > 0.5) first_move = k;
      iae += std::abs(ref[k] - y) * 0.01;
      double u = 0;
      (void)gpc.step(y, &ref[k], 21, u);
      plant.u.push_back(u);
    }
    lead_samples = 250 - first_move;  // the ramp starts at k = 250
    return iae;
  };
  double lead_prev = 0, lead_none = 0;
  const double iae_prev = run(20, lead_prev);
  const double iae_none = run(0, lead_none);
  CHECK(iae_prev < 0.5 * iae_none);
  CHECK(lead_prev > 0);    // moves before the set point does
  CHECK(lead_none <= 0);   // without preview it cannot
}

TEST_CASE("constrained GPC respects its limits and equals the unconstrained law when they are "
          "inactive", "[gpc][qp]") {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 12; ++trial) {
    const CarimaModel m = random_model(rng, trial % 2 == 0, trial % 3 == 0);
    GpcParams loose;
    loose.u_min = -1e6;
    loose.u_max = 1e6;
    GpcParams free_params = loose;
    loose.constrained = true;
    loose.du_max = 1e6;
    GpcParams tight = loose;
    tight.u_min = -3.0;
    tight.u_max = 2.0;
    tight.du_max = 0.4;
    Gpc uncon(m, free_params), con_loose(m, loose), con_tight(m, tight);
    uncon.reset(0, 0);
    con_loose.reset(0, 0);
    con_tight.reset(0, 0);
    PositionSim p1(m), p2(m), p3(m);
    double prev_u3 = 0;
    int active_steps = 0;
    for (int t = 0; t < 400; ++t) {
      const double w = (t / 100) % 2 == 0 ? 20.0 : -15.0;
      double u1 = 0, u2 = 0, u3 = 0;
      (void)uncon.step(p1.output_now(), &w, 1, u1);
      const StepStatus s2 = con_loose.step(p2.output_now(), &w, 1, u2);
      const StepStatus s3 = con_tight.step(p3.output_now(), &w, 1, u3);
      p1.u.push_back(u1);
      p2.u.push_back(u2);
      p3.u.push_back(u3);
      INFO("trial " << trial << " t " << t);
      CHECK(s2 == StepStatus::kOk);
      CHECK(u2 == Approx(u1).margin(1e-9 * (1 + std::abs(u1))));
      CHECK(u3 <= tight.u_max + 1e-9);
      CHECK(u3 >= tight.u_min - 1e-9);
      CHECK(std::abs(u3 - prev_u3) <= tight.du_max + 1e-9);
      CHECK(s3 != StepStatus::kQpIterLimit);
      if (s3 == StepStatus::kConstrained) ++active_steps;
      prev_u3 = u3;
    }
    CHECK(active_steps > 0);  // the tight limits were actually exercised
  }
}

TEST_CASE("GPC configuration errors name the parameter", "[gpc]") {
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  using Catch::Matchers::Contains;
  GpcParams p;
  p.nu = 0;
  CHECK_THROWS_WITH(Gpc(m, p), Contains("nu"));
  p = GpcParams{};
  p.n2 = 0;
  CHECK_THROWS_WITH(Gpc(m, p), Contains("n2"));
  p = GpcParams{};
  p.lambda = -1;
  CHECK_THROWS_WITH(Gpc(m, p), Contains("lambda"));
  p = GpcParams{};
  p.u_min = 5;
  p.u_max = -5;
  CHECK_THROWS_AS(Gpc(m, p), digitus::ConfigError);
}

TEST_CASE("GPC holds its output on non-finite input", "[gpc]") {
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  Gpc gpc(m);
  gpc.reset(0, 3.0);
  double u = 0;
  const double w = NAN;
  CHECK(gpc.step(1.0, &w, 1, u) == StepStatus::kInvalidInput);
  CHECK(u == 3.0);
  const double w2 = 1.0;
  CHECK(gpc.step(NAN, &w2, 1, u) == StepStatus::kInvalidInput);
  CHECK(u == 3.0);
  CHECK(gpc.step(1.0, nullptr, 0, u) == StepStatus::kInvalidInput);
}

TEST_CASE("zoh_integrator_lag samples the continuous step response exactly", "[carima]") {
  const double k = 4.0, tau = 0.05, ts = 0.01;
  const CarimaModel m = zoh_integrator_lag(k, tau, ts);
  const Eigen::VectorXd s = step_response(m.position_a(), m.b, m.nk, 60);
  for (int i = 0; i < 60; ++i) {
    const double t = i * ts;  // step applied at t = 0, held by the ZOH
    const double exact = k * (t - tau * (1 - std::exp(-t / tau)));
    CHECK(s[i] == Approx(exact).margin(1e-12));
  }
}

TEST_CASE("GPC contains a non-finite step - last output held, bumpless restart", "[gpc]") {
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  for (const bool constrained : {false, true}) {
    INFO("constrained " << constrained);
    GpcParams p;
    p.constrained = constrained;
    Gpc gpc(m, p);
    gpc.reset(10.0, 0.0);
    const double w = 20.0;
    double u = 0;
    for (int k = 0; k < 5; ++k) REQUIRE(gpc.step(10.0, &w, 1, u) != StepStatus::kDiverged);
    // Finite measurements at the edge of double (a broken sensor path): the free response
    // overflows, inf - inf makes NaN. Every output stays finite and within the limits; a
    // diverged step returns the output before it.
    int diverged = 0;
    double before = u;
    for (int k = 0; k < 8; ++k) {
      const double y = k % 2 == 0 ? 1.7e308 : -1.7e308;
      const StepStatus s = gpc.step(y, &w, 1, u);
      CHECK(std::isfinite(u));
      CHECK(u >= p.u_min);
      CHECK(u <= p.u_max);
      if (s == StepStatus::kDiverged) {
        ++diverged;
        CHECK(u == before);
      }
      before = u;
    }
    CHECK(diverged >= 1);
    CHECK(gpc.divergences() == static_cast<std::uint64_t>(diverged));
    // Nothing non-finite stays in the memory: with sane measurements it runs on normally
    // (the first may still see the huge restart point in its memory, and is contained too).
    for (int k = 0; k < 60; ++k) {
      const StepStatus s = gpc.step(10.0, &w, 1, u);
      CHECK(std::isfinite(u));
      if (k >= 2) CHECK(s != StepStatus::kDiverged);
    }
  }
}

TEST_CASE("GPC design refuses a model whose numbers overflow it", "[gpc]") {
  CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  m.b *= 1e300;
  CHECK_THROWS_AS(Gpc(m), digitus::ModelError);
  CHECK_THROWS_WITH(Gpc(m), Catch::Matchers::Contains("non-finite"));
}

TEST_CASE("quantization-aware GPC: the estimate stays in the reading's cell, and q = 0 is the "
          "paper's law", "[gpc][quantization]") {
  // A finger-like model as plant, its output read by a quantizer of step q (round to the
  // nearest level, as the simulated encoder): the estimate the law uses is always within half
  // a step of the reading. With q = 0 the law runs on the reading itself and equals a Gpc
  // built without the option, sample for sample.
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  const double q = 360.0 / 250.0;
  GpcParams pq;
  pq.quantization = q;
  Gpc aware(m, pq), plain(m), plain_q0(m, GpcParams{});
  aware.reset(0, 0);
  plain.reset(0, 0);
  plain_q0.reset(0, 0);
  PositionSim plant_a(m), plant_p(m);
  std::vector<double> ref(1400 + 64);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double t = static_cast<double>(k) * 0.01;
    ref[k] = t < 2.5 ? 0 : t < 3.5 ? 100 * (t - 2.5) : 100;
  }
  int inside_moves = 0;
  for (int k = 0; k < 1400; ++k) {
    const double ya = std::floor(plant_a.output_now() / q + 0.5) * q;
    const double yp = std::floor(plant_p.output_now() / q + 0.5) * q;
    double ua = 0, up = 0, up0 = 0;
    (void)aware.step(ya, &ref[k], 21, ua);
    (void)plain.step(yp, &ref[k], 21, up);
    (void)plain_q0.step(yp, &ref[k], 21, up0);
    INFO("k " << k);
    REQUIRE(aware.last_output_estimate() >= ya - 0.5 * q - 1e-12);
    REQUIRE(aware.last_output_estimate() <= ya + 0.5 * q + 1e-12);
    if (aware.last_output_estimate() != ya) ++inside_moves;
    REQUIRE(plain.last_output_estimate() == yp);
    REQUIRE(up0 == up);
    plant_a.u.push_back(ua);
    plant_p.u.push_back(up);
  }
  CHECK(inside_moves > 100);  // the estimate did leave the cell centre
  // On the quantized linear plant (no stiction) it still holds the set point to the encoder's
  // resolution, with a settled input.
  CHECK(std::abs(plant_a.y.back() - 100.0) <= q);
  CHECK(std::abs(plant_a.u[1399] - plant_a.u[1398]) < 1e-3);
}

TEST_CASE("GPC quantization must be >= 0", "[gpc][quantization]") {
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  GpcParams p;
  p.quantization = -1.0;
  CHECK_THROWS_WITH(Gpc(m, p), Catch::Matchers::Contains("quantization"));
}

TEST_CASE("closed loop on a quantized plant: the GPC (quantization off) equals eq. 14 solved "
          "directly, every step", "[gpc][quantization]") {
  // The paper's eq. 14 with the CARIMA predictor (C = 1): A_pos Delta yhat = z^-nk B Delta u,
  // run forward from the measured history, J minimised by a dense least-squares solve at every
  // step, in closed loop with a 1.44 deg quantizer on the measurement (so the history never
  // satisfies the model exactly). Independent of Gpc's G, F and gain.
  const CarimaModel m = zoh_integrator_lag(5.0, 0.03, 0.01);
  GpcParams p;  // N1 = 1, N2 = 50, Nu = 10, alpha = 0.8, lambda = 1
  p.u_min = -1e9;
  p.u_max = 1e9;
  CarimaModel m1 = m;
  m1.c = Poly::Ones(1);
  Gpc gpc(m1, p);
  gpc.reset(0, 0);
  const Poly ap = m.position_a();
  std::vector<double> at(ap.size() + 1, 0.0);  // A~ = A_pos (1 - z^-1), by hand
  for (Eigen::Index i = 0; i < ap.size(); ++i) {
    at[i] += ap[i];
    at[i + 1] -= ap[i];
  }
  const double q = 1.44;
  PositionSim plant(m);
  std::vector<double> y_meas, du_hist;  // measured y(0..t), applied du(0..t-1)
  double u_prev = 0;
  std::vector<double> ref(400 + 64);
  for (std::size_t k = 0; k < ref.size(); ++k) ref[k] = k < 50 ? 0.0 : k < 150 ? (k - 50) * 0.5 : 50.0;
  // yhat(t+1..t+n2) for future increments x (zero after Nu).
  auto predict = [&](const Eigen::VectorXd& x) {
    std::vector<double> y = y_meas, du = du_hist;
    for (int j = 0; j < p.n2; ++j) du.push_back(j < x.size() ? x[j] : 0.0);
    std::vector<double> out;
    const long t = static_cast<long>(y_meas.size()) - 1;
    for (int i = 1; i <= p.n2; ++i) {
      const long s = t + i;
      double v = 0;
      for (std::size_t a = 1; a < at.size(); ++a)
        if (s - static_cast<long>(a) >= 0) v -= at[a] * y[s - a];
      for (Eigen::Index l = 0; l < m.b.size(); ++l) {
        const long k = s - m.nk - l;
        if (k >= 0) v += m.b[l] * du[k];
      }
      y.push_back(v);
      out.push_back(v);
    }
    return out;
  };
  double worst = 0;
  for (int t = 0; t < 400; ++t) {
    const double y = std::floor(plant.output_now() / q + 0.5) * q;
    y_meas.push_back(y);
    double u = 0;
    (void)gpc.step(y, &ref[t], 21, u);
    const auto y0 = predict(Eigen::VectorXd::Zero(p.nu));
    Eigen::MatrixXd mat = Eigen::MatrixXd::Zero(p.n2 + p.nu, p.nu);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p.n2 + p.nu);
    for (int j = 0; j < p.nu; ++j) {
      Eigen::VectorXd ej = Eigen::VectorXd::Zero(p.nu);
      ej[j] = 1.0;
      const auto yj = predict(ej);
      for (int i = 0; i < p.n2; ++i) mat(i, j) = std::sqrt(p.alpha) * (yj[i] - y0[i]);
      mat(p.n2 + j, j) = std::sqrt(p.lambda);
    }
    for (int i = 0; i < p.n2; ++i)
      rhs[i] = std::sqrt(p.alpha) * (ref[t + std::min(i + 1, 20)] - y0[i]);
    const double du_direct = mat.colPivHouseholderQr().solve(rhs)[0];
    const double du_gpc = u - u_prev;
    worst = std::max(worst, std::abs(du_gpc - du_direct) / (1.0 + std::abs(du_direct)));
    // The loop runs on the direct solution, so both see the same history.
    du_hist.push_back(du_direct);
    u_prev += du_direct;
    gpc.set_applied_input(u_prev);
    plant.u.push_back(u_prev);
  }
  INFO("worst relative difference " << worst);
  CHECK(worst < 1e-10);
  CHECK(std::abs(y_meas.back() - 50.0) <= q);  // and the loop did its job
}
