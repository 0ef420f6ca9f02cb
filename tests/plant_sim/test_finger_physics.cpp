// The simulated finger against physics: holding, energy, limits, closing speed, the linear
// approximation, break-away duty, determinism. Expected values come from closed forms of the
// parameters or from conservation laws, never from numbers the simulator printed.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "digitus/plant_sim/hand.hpp"

using namespace digitus::plant_sim;

namespace {
constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;
constexpr Posture kPostures[] = {Posture::kPalmUp, Posture::kPalmDown, Posture::kPalmPerpendicular};

FingerParams index_params() { return default_hand_params().fingers[1]; }

double run(Finger& f, double duty, double seconds, double ts = 0.01) {
  const int n = static_cast<int>(std::lround(seconds / ts));
  for (int k = 0; k < n; ++k) {
    REQUIRE(f.step(duty, ts) == StepStatus::kOk);
  }
  return f.true_deg();
}

// Bitwise equality on purpose (determinism), NaN-free values.
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }  // NOLINT
}  // namespace

TEST_CASE("zero duty holds every DoF in every posture for seconds", "[plant][stiction]") {
  const auto hp = default_hand_params();
  for (std::size_t id = 0; id < kNumFingers; ++id) {
    for (Posture posture : kPostures) {
      for (double start : {5.0, 45.0, 85.0}) {
        CAPTURE(id, to_string(posture), start);
        Finger f(hp.fingers[id], posture);
        f.reset(start);
        run(f, 0.0, 5.0);
        CHECK(same_bits(f.true_deg(), start));
        CHECK(f.velocity_deg_s() == 0.0);
        // Moving, then released: it stops and stays stopped.
        run(f, 30.0, 0.2);
        REQUIRE(f.true_deg() > start);
        run(f, 0.0, 0.5);
        const double held = f.true_deg();
        run(f, 0.0, 3.0);
        CHECK(same_bits(f.true_deg(), held));
        CHECK(f.stuck());
      }
    }
  }
}

TEST_CASE("the hold comes from stiction: too little of it and gravity moves the finger",
          "[plant][stiction]") {
  // Negative control for the test above: stiction at a fifth of m g l_c. The shorted motor
  // (0 % duty) is then a back-driven brake, c = N^2 Kt Ke / (eta R) + b, and the finger creeps
  // at v = (r m g l_c cos(phi) - coulomb) / c, closing palm down and opening palm up.
  auto p = index_params();
  const double mgl = p.mass_kg * kG * p.com_distance_m;
  p.static_nm = 0.2 * mgl;
  p.coulomb_nm = 0.1 * mgl;
  const double th = 30.0 * kPi / 180.0, span = p.max_deg * kPi / 180.0;
  const double eps = p.linkage_nonlinearity;
  const double phi = th + eps * span / kPi * std::sin(kPi * th / span);  // documented linkage
  const double r = 1.0 + eps * std::cos(kPi * th / span);
  const double c = p.gear_ratio * p.gear_ratio * p.torque_constant_nm_per_a *
                       p.back_emf_v_s_per_rad / (p.gear_efficiency * p.resistance_ohm) +
                   p.viscous_nm_s_per_rad;
  const double creep_deg_s = (r * mgl * std::cos(phi) - p.coulomb_nm) / c * 180.0 / kPi;
  REQUIRE(creep_deg_s > 0.1);
  Finger down(p, Posture::kPalmDown);
  down.reset(30.0);
  CHECK(run(down, 0.0, 3.0) - 30.0 == Approx(3.0 * creep_deg_s).epsilon(0.1));
  Finger up(p, Posture::kPalmUp);
  up.reset(30.0);
  CHECK(30.0 - run(up, 0.0, 3.0) == Approx(3.0 * creep_deg_s).epsilon(0.1));
}

TEST_CASE("break-away duty matches the static friction in closed form", "[plant][stiction]") {
  // No gravity (index, palm perpendicular). The stalled motor carries i = d V / (R + d^2 R_s);
  // it breaks away when eta N Kt i > static_nm.
  const auto p = index_params();
  auto stall_torque = [&](double d_pct) {
    const double d = d_pct / 100.0;
    const double i = d * p.battery_v / (p.resistance_ohm + d * d * p.supply_resistance_ohm);
    return p.gear_efficiency * p.gear_ratio * p.torque_constant_nm_per_a * i;
  };
  double lo = 0.0, hi = 100.0;  // bisection for the duty whose stall torque is static_nm
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (stall_torque(mid) > p.static_nm ? hi : lo) = mid;
  }
  const double d_break = lo;
  REQUIRE(d_break > 1.0);
  Finger f(p, Posture::kPalmPerpendicular);
  f.reset(40.0);
  CHECK(run(f, 0.97 * d_break, 2.0) == 40.0);
  CHECK(run(f, -0.97 * d_break, 2.0) == 40.0);
  CHECK(run(f, 1.03 * d_break, 2.0) > 40.5);
}

namespace {
// Runs a seeded +-40 % walk and returns the energy-balance residual relative to energy_j().
double energy_residual(Posture posture, double step_s) {
  auto p = index_params();
  p.step_s = step_s;
  Finger f(p, posture);
  f.reset(55.0);
  // Seeded +-40 % steps every 50 ms (a random walk kept inside the range, so no end stop).
  NoiseSource rng(7);
  const double pe0 = f.potential_j();
  double duty = 0.0;
  for (int k = 0; k < 400; ++k) {
    if (k % 5 == 0) {
      duty = rng.gaussian() > 0 ? 40.0 : -40.0;
      if (f.true_deg() > 85.0) {
        duty = -40.0;
      }
      if (f.true_deg() < 25.0) {
        duty = 40.0;
      }
    }
    REQUIRE(f.step(duty, 0.01) == StepStatus::kOk);
  }
  run(f, 0.0, 0.3);  // coast to rest: the kinetic energy goes into friction and braking
  CHECK(f.kinetic_j() == 0.0);
  CHECK(f.impact_loss_j() == 0.0);
  const double in = f.energy_j() - f.regenerated_j();
  const double stored = f.kinetic_j() + (f.potential_j() - pe0) + f.magnetic_j();
  const double lost = f.friction_loss_j() + f.copper_loss_j() + f.gear_loss_j() + f.impact_loss_j();
  REQUIRE(f.energy_j() > 1.0);
  CHECK(f.friction_loss_j() > 0.05 * f.energy_j());  // friction does dissipate
  CHECK(f.gear_loss_j() > 0.0);
  return (in - stored - lost) / f.energy_j();
}
}  // namespace

TEST_CASE("energy balance: battery = kinetic + potential + magnetic + losses", "[plant][energy]") {
  // The electrical side freezes the speed over a substep, the mechanical side uses the
  // trapezoid: an O(step) mismatch. Tolerance 0.5 % of the energy drawn at the default step,
  // and the residual must shrink with the step (a modelling error would not).
  for (Posture posture : kPostures) {
    CAPTURE(to_string(posture));
    const double r1 = energy_residual(posture, 1e-4);
    const double r4 = energy_residual(posture, 2.5e-5);
    CHECK(std::fabs(r1) < 5e-3);
    CHECK(std::fabs(r4) < 0.35 * std::fabs(r1));
  }
}

TEST_CASE("stalled at an end stop the battery energy is V^2 d^2 / R_total * t", "[plant][energy]") {
  const auto p = index_params();
  Finger f(p, Posture::kPalmUp);
  f.reset(p.max_deg);
  const double d = 0.5;
  run(f, 100.0 * d, 1.0);
  CHECK(f.true_deg() == p.max_deg);
  const double r_total = p.resistance_ohm + d * d * p.supply_resistance_ohm;
  const double expected = p.battery_v * p.battery_v * d * d / r_total * 1.0;
  // The L/R = 0.25 ms start-up transient is the only difference: 0.025 % of a second.
  CHECK(f.energy_j() == Approx(expected).epsilon(1e-3));
  CHECK(f.copper_loss_j() == Approx(expected).epsilon(1e-3));
  CHECK(f.current_a() == Approx(d * p.battery_v / r_total).epsilon(1e-9));
}

TEST_CASE("end stops hold under full duty, without tunnelling", "[plant][limits]") {
  const auto hp = default_hand_params();
  for (std::size_t id = 0; id < kNumFingers; ++id) {
    for (Posture posture : kPostures) {
      CAPTURE(id, to_string(posture));
      const auto& p = hp.fingers[id];
      Finger f(p, posture);
      f.reset(0.5 * (p.min_deg + p.max_deg));
      double peak = -1e9;
      for (int k = 0; k < 200; ++k) {
        REQUIRE(f.step(100.0, 0.01) == StepStatus::kOk);
        peak = std::max(peak, f.true_deg());
      }
      CHECK(peak == p.max_deg);
      CHECK(f.true_deg() == p.max_deg);
      CHECK(f.velocity_deg_s() == 0.0);
      CHECK(f.impact_loss_j() > 0.0);
      // One long step (many substeps) must not carry it through the stop either.
      REQUIRE(f.step(-100.0, 5.0) == StepStatus::kOk);
      CHECK(f.true_deg() == p.min_deg);
      CHECK(f.measured_deg() == Approx(p.min_deg).margin(0.72));
    }
  }
}

TEST_CASE("full duty closes a finger by 100 deg in 0.3 to 0.7 s", "[plant][speed]") {
  const auto hp = default_hand_params();
  for (std::size_t id = 0; id < kNumFingers; ++id) {
    for (Posture posture : kPostures) {
      CAPTURE(id, to_string(posture));
      const auto& p = hp.fingers[id];
      // DoFs with a shorter range: scale the 100 deg target to their range.
      const double target = std::min(100.0, p.max_deg - 2.0);
      Finger f(p, posture);
      f.reset(0.0);
      double t = 0.0;
      while (f.true_deg() < target && t < 2.0) {
        REQUIRE(f.step(100.0, 0.001) == StepStatus::kOk);
        t += 0.001;
      }
      CHECK(t * 100.0 / target > 0.3);
      CHECK(t * 100.0 / target < 0.7);
    }
  }
}

TEST_CASE("the linear approximation matches a small step away from friction effects",
          "[plant][linear]") {
  // Every DoF in the posture where gravity is normal to its plane of motion (perpendicular
  // for flexions, palm up for the abduction), already sliding so the Coulomb torque is a
  // constant offset: the step 30 % -> 40 % must add K * 10 % to the speed with a first-order
  // time constant tau. Tolerances: 1 % on K (the supply resistance makes the motor loop
  // d^2 R_s = 0.01 ohm stiffer), 3 % on tau (L, the linkage's varying inertia, 1 ms sampling).
  const auto hp = default_hand_params();
  for (std::size_t id = 0; id < kNumFingers; ++id) {
    CAPTURE(id);
    const auto& p = hp.fingers[id];
    Finger f(p, p.motion == Motion::kFlexion ? Posture::kPalmPerpendicular : Posture::kPalmUp);
    const LinearApprox la = f.linear_approx();
    REQUIRE(la.gain_deg_per_s_per_pct > 0.0);
    REQUIRE(la.tau_s > 0.0);
    f.reset(20.0);
    run(f, 30.0, 0.25, 0.001);  // ~8 tau: steady
    const double v0 = f.velocity_deg_s();
    const double x0 = f.true_deg();
    std::vector<double> v;
    for (int k = 0; k < 250; ++k) {
      REQUIRE(f.step(40.0, 0.001) == StepStatus::kOk);
      v.push_back(f.velocity_deg_s());
    }
    REQUIRE(f.true_deg() < p.max_deg - 5.0);
    const double dv = v.back() - v0;
    CHECK(dv == Approx(10.0 * la.gain_deg_per_s_per_pct).epsilon(0.01));
    // Time to 63.2 % of the speed change, interpolated between 1 ms samples.
    double t63 = -1.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] - v0 >= (1.0 - std::exp(-1.0)) * dv) {
        const double prev = k == 0 ? v0 : v[k - 1];
        t63 =
            0.001 * (static_cast<double>(k) + (v0 + 0.632120558828558 * dv - prev) / (v[k] - prev));
        break;
      }
    }
    CHECK(t63 == Approx(la.tau_s).epsilon(0.03));
    // Position: the ramp of the first-order lag, x(t) = x0 + v0 t + dv (t - tau (1 - e^-t/tau)).
    const double t = 0.25;
    const double x_lin = x0 + v0 * t + dv * (t - la.tau_s * (1.0 - std::exp(-t / la.tau_s)));
    CHECK(f.true_deg() == Approx(x_lin).margin(0.02 * (f.true_deg() - x0)));
  }
}

TEST_CASE("same inputs and seed give bit-identical output, the seed changes only the noise",
          "[plant][determinism]") {
  auto p = index_params();
  p.noise_deg = 0.5;
  auto trace = [&](std::uint64_t seed) {
    Finger f(p, Posture::kPalmUp, seed);
    f.reset(30.0);
    NoiseSource duty_rng(99);
    std::vector<double> out;
    for (int k = 0; k < 500; ++k) {
      const double duty = 25.0 * duty_rng.gaussian();
      (void)f.step(duty, 0.01);
      out.push_back(f.measured_deg());
      out.push_back(f.true_deg());
      out.push_back(f.current_a());
      out.push_back(f.energy_j());
    }
    return out;
  };
  const auto a = trace(5), b = trace(5), c = trace(6);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  std::size_t measured_diff = 0, true_diff = 0;
  for (std::size_t k = 0; k < a.size(); k += 4) {
    measured_diff += a[k] != c[k];
    true_diff += a[k + 1] != c[k + 1];
  }
  CHECK(measured_diff > 50);  // noise depends on the seed...
  CHECK(true_diff == 0);      // ...the physics does not
}

TEST_CASE("a load torque beyond stiction back-drives the finger, below it holds", "[plant][load]") {
  const auto p = index_params();
  Finger f(p, Posture::kPalmPerpendicular);
  const double theta = 50.0 * kPi / 180.0;
  const double r = f.ratio_of(theta);  // joint torque reaches the shaft times dphi/dtheta
  f.reset(50.0);
  f.set_load_torque(-0.8 * p.static_nm / r);
  CHECK(run(f, 0.0, 2.0) == 50.0);
  f.set_load_torque(-1.2 * p.static_nm / r);
  CHECK(run(f, 0.0, 2.0) < 49.0);
  f.set_load_torque(0.0);
}

TEST_CASE("bad per-cycle input gives a status, never an exception", "[plant][status]") {
  Finger f(index_params());
  f.reset(40.0);
  CHECK(f.step(std::nan(""), 0.01) == StepStatus::kInvalidDuty);
  CHECK(f.true_deg() == 40.0);  // 0 % applied: holds
  CHECK(f.step(250.0, 0.01) == StepStatus::kDutyClamped);
  const double t = f.time_s();
  CHECK(f.step(10.0, 0.0) == StepStatus::kInvalidDt);
  CHECK(f.step(10.0, -1.0) == StepStatus::kInvalidDt);
  CHECK(f.step(10.0, INFINITY) == StepStatus::kInvalidDt);
  CHECK(f.time_s() == t);
}

TEST_CASE("the hand steps six fingers with their own parameters", "[plant][hand]") {
  Hand hand;
  hand.reset({10, 10, 10, 10, 10, 10});
  std::array<double, kNumFingers> duty{};
  duty[2] = 50.0;
  for (int k = 0; k < 50; ++k) {
    REQUIRE(hand.step(duty, 0.01) == StepStatus::kOk);
  }
  const auto m = hand.measured_deg();
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    if (i == 2) {
      CHECK(m[i] > 30.0);
    } else {
      CHECK(m[i] == Approx(10.0).margin(0.72));
    }
  }
  CHECK(hand.energy_j() == Approx(hand.finger(2).energy_j()));
  CHECK(hand.finger(0).params().max_deg == 90.0);
  CHECK(hand.finger(5).params().motion == Motion::kAbduction);
}
