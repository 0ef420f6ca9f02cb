#include "digitus/plant_sim/finger.hpp"

#include <algorithm>
#include <cmath>

namespace digitus::plant_sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kGravity = 9.81;  // m/s^2
constexpr double sign_of(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }
}  // namespace

std::string_view to_string(StepStatus s) {
  switch (s) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kDutyClamped:
      return "duty_clamped";
    case StepStatus::kInvalidDuty:
      return "invalid_duty";
    case StepStatus::kInvalidDt:
      return "invalid_dt";
  }
  return "unknown";
}

// splitmix64 (Steele, Lea & Flood 2014): a full-period 64-bit generator, trivially seedable.
std::uint64_t NoiseSource::next_u64() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Box-Muller transform on two uniforms in (0, 1].
double NoiseSource::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

Finger::Finger(FingerParams p, Posture posture, std::uint64_t seed)
    : p_(p), posture_(posture), seed_(seed), noise_(seed) {
  p_.validate();
  min_rad_ = p_.min_deg / kDegPerRad;
  max_rad_ = p_.max_deg / kDegPerRad;
  span_rad_ = max_rad_ - min_rad_;
  reset(0.0);
}

void Finger::reset(double angle_deg) {
  if (!std::isfinite(angle_deg)) {
    angle_deg = 0.0;
  }
  theta_ = std::clamp(angle_deg / kDegPerRad, min_rad_, max_rad_);
  v_ = 0.0;
  i_ = 0.0;
  t_ = 0.0;
  stuck_ = true;
  e_drawn_ = e_regen_ = e_friction_ = e_copper_ = e_gear_ = e_impact_ = e_load_ = 0.0;
  noise_ = NoiseSource(seed_);
  update_encoder();
}

// Linkage (docs/plant_sim.md): a four-bar-like rod mechanism whose transmission ratio falls
// from 1 + eps (open) to 1 - eps (closed); phi = theta at both end stops.
double Finger::ratio_of(double theta) const noexcept {
  return 1.0 + p_.linkage_nonlinearity * std::cos(kPi * (theta - min_rad_) / span_rad_);
}
double Finger::phi_of(double theta) const noexcept {
  return theta +
         p_.linkage_nonlinearity * span_rad_ / kPi * std::sin(kPi * (theta - min_rad_) / span_rad_);
}

// Potential V = s m g l sin(phi); s = +1 where flexion/abduction lifts the finger against
// gravity, -1 where gravity helps it, 0 where gravity is normal to the plane of motion.
namespace {
double gravity_sign(Motion m, Posture p) {
  if (m == Motion::kFlexion) {
    if (p == Posture::kPalmUp) {
      return 1.0;
    }
    if (p == Posture::kPalmDown) {
      return -1.0;
    }
    return 0.0;
  }
  return p == Posture::kPalmPerpendicular ? 1.0 : 0.0;  // thumb on top, abducts upwards
}
}  // namespace

double Finger::gravity_joint_nm(double phi) const noexcept {
  return -gravity_sign(p_.motion, posture_) * p_.mass_kg * kGravity * p_.com_distance_m *
         std::cos(phi);
}

double Finger::potential_j() const noexcept {
  return gravity_sign(p_.motion, posture_) * p_.mass_kg * kGravity * p_.com_distance_m *
         std::sin(phi_of(theta_));
}

// M(theta) = N^2 J_rotor + J_finger (dphi/dtheta)^2: kinetic energy at the output shaft.
double Finger::inertia(double theta) const noexcept {
  const double r = ratio_of(theta);
  return p_.gear_ratio * p_.gear_ratio * p_.rotor_inertia_kg_m2 + p_.finger_inertia_kg_m2 * r * r;
}

double Finger::kinetic_j() const noexcept { return 0.5 * inertia(theta_) * v_ * v_; }
double Finger::magnetic_j() const noexcept { return 0.5 * p_.inductance_h * i_ * i_; }
double Finger::true_deg() const noexcept { return theta_ * kDegPerRad; }
double Finger::flexion_deg() const noexcept { return phi_of(theta_) * kDegPerRad; }
double Finger::velocity_deg_s() const noexcept { return v_ * kDegPerRad; }
double Finger::measured_deg() const noexcept {
  return static_cast<double>(counts_) * 360.0 / p_.counts_per_turn;
}

void Finger::update_encoder() noexcept {
  double deg = theta_ * kDegPerRad;
  if (p_.noise_deg > 0.0) {
    deg += p_.noise_deg * noise_.gaussian();
  }
  // Edges half a count either side of each multiple of 360/cpr (homed at 0 deg).
  counts_ = static_cast<std::int64_t>(std::floor(deg * p_.counts_per_turn / 360.0 + 0.5));
}

LinearApprox Finger::linear_approx() const noexcept {
  const double n = p_.gear_ratio, eta = p_.gear_efficiency;
  const double c =
      eta * n * n * p_.torque_constant_nm_per_a * p_.back_emf_v_s_per_rad / p_.resistance_ohm +
      p_.viscous_nm_s_per_rad;  // total damping at the shaft, N m s/rad
  const double mid = 0.5 * (min_rad_ + max_rad_);
  LinearApprox out;
  out.gain_deg_per_s_per_pct = eta * n * p_.torque_constant_nm_per_a * p_.battery_v /
                               (100.0 * p_.resistance_ohm * c) * kDegPerRad;
  out.tau_s = inertia(mid) / c;
  return out;
}

StepStatus Finger::step(double duty_pct, double dt_s) noexcept {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    return StepStatus::kInvalidDt;
  }
  StepStatus status = StepStatus::kOk;
  if (!std::isfinite(duty_pct)) {
    duty_pct = 0.0;
    status = StepStatus::kInvalidDuty;
  } else if (duty_pct > 100.0 || duty_pct < -100.0) {
    duty_pct = std::clamp(duty_pct, -100.0, 100.0);
    status = StepStatus::kDutyClamped;
  }
  // Equal substeps no longer than step_s; the count is capped so a huge dt cannot hang a
  // control loop (10^7 substeps = 1000 s at the default step).
  const double n_real = std::ceil(dt_s / p_.step_s - 1e-9);
  const long n = static_cast<long>(std::clamp(n_real, 1.0, 1e7));
  const double h = dt_s / static_cast<double>(n);
  const double d = duty_pct / 100.0;
  // The electrical coefficients depend only on d and h: computed once per step.
  ElectricalStep e;
  e.d = d;
  e.h = h;
  e.r_eff = p_.resistance_ohm + d * d * p_.supply_resistance_ohm;
  e.tau_e = p_.inductance_h / e.r_eff;
  e.a = std::exp(-h / e.tau_e);
  e.g = e.tau_e * (1.0 - e.a);              // integral of exp(-t/tau_e) over [0, h]
  e.q = 0.5 * e.tau_e * (1.0 - e.a * e.a);  // integral of exp(-2t/tau_e) over [0, h]
  for (long k = 0; k < n; ++k) {
    substep(e);
  }
  update_encoder();
  return status;
}

void Finger::substep(const ElectricalStep& e) noexcept {
  const double d = e.d, h = e.h, r_eff = e.r_eff, a = e.a, g = e.g;
  const double n = p_.gear_ratio, eta = p_.gear_efficiency;

  // --- Electrical, exact for a speed frozen over the substep (L/R ~ 0.25 ms < step is fine):
  // averaged H-bridge: motor sees d V_b behind d^2 R_s; battery current is d i.
  const double i_ss = (d * p_.battery_v - p_.back_emf_v_s_per_rad * n * v_) / r_eff;
  const double di0 = i_ - i_ss;
  const double i_bar = i_ss + di0 * g / h;
  const double e_batt = p_.battery_v * d * i_bar * h;
  if (e_batt >= 0.0) {
    e_drawn_ += e_batt;
  } else {
    e_regen_ -= e_batt;
  }
  e_copper_ += r_eff * (i_ss * i_ss * h + 2.0 * i_ss * di0 * g + di0 * di0 * e.q);
  i_ = i_ss + di0 * a;
  if (std::fabs(i_) < 1e-15) {
    i_ = 0.0;  // no denormals while the current decays to 0
  }

  // --- Mechanical, at the output shaft.
  const double tau_m = n * p_.torque_constant_nm_per_a * i_bar;  // before gear losses
  // Linkage at theta (same formulas as ratio_of / phi_of, one sin and one cos).
  const double eps = p_.linkage_nonlinearity;
  const double arg = kPi * (theta_ - min_rad_) / span_rad_;
  const double sn = std::sin(arg), cs = std::cos(arg);
  const double r = 1.0 + eps * cs;
  const double phi = theta_ + eps * span_rad_ / kPi * sn;
  const double rp = -eps * kPi / span_rad_ * sn;  // d ratio / d theta
  const double m =
      p_.gear_ratio * p_.gear_ratio * p_.rotor_inertia_kg_m2 + p_.finger_inertia_kg_m2 * r * r;
  const double dm = 2.0 * p_.finger_inertia_kg_m2 * r * rp;
  const double tau_ext = r * (gravity_joint_nm(phi) + load_nm_);  // joint -> shaft

  // Gear efficiency: output torque eta*tau_m when the motor drives, tau_m/eta when the load
  // back-drives it. At rest the direction of motion decides; if neither is consistent the
  // gear friction alone locks the shaft (net torque 0).
  double tau_out;
  if (v_ != 0.0) {
    tau_out = (tau_m * v_ > 0.0) ? eta * tau_m : tau_m / eta;
  } else if (tau_m == 0.0) {
    tau_out = 0.0;
  } else if (tau_m * (eta * tau_m + tau_ext) > 0.0) {
    tau_out = eta * tau_m;
  } else if (tau_m * (tau_m / eta + tau_ext) < 0.0) {
    tau_out = tau_m / eta;
  } else {
    tau_out = -tau_ext;
  }
  // Lagrange: M theta'' + M'/2 theta'^2 = sum of torques.
  const double tau_a = tau_out + tau_ext - p_.viscous_nm_s_per_rad * v_ - 0.5 * dm * v_ * v_;

  double tau_f;  // Coulomb friction
  if (stuck_) {
    const bool into_max = theta_ >= max_rad_ && tau_a >= 0.0;
    const bool into_min = theta_ <= min_rad_ && tau_a <= 0.0;
    if (into_max || into_min || std::fabs(tau_a) <= p_.static_nm) {
      t_ += h;  // stiction or the end stop holds: no motion, no work
      return;
    }
    stuck_ = false;  // break-away (Karnopp stick-slip)
    tau_f = -p_.coulomb_nm * sign_of(tau_a);
  } else {
    tau_f = -p_.coulomb_nm * sign_of(v_);
  }

  const double acc = (tau_a + tau_f) / m;
  double v_new = v_ + h * acc;
  double dtheta;
  if (v_ != 0.0 && v_new * v_ <= 0.0) {
    // Friction can stop the shaft but never reverse it: stop at t* = -v/acc, then stick.
    const double t_star = -v_ / acc;
    dtheta = 0.5 * v_ * t_star;
    v_new = 0.0;
    stuck_ = true;
  } else {
    dtheta = 0.5 * h * (v_ + v_new);  // trapezoid: sum of torque * dtheta = d(kinetic)
  }

  // Inelastic end stops: motion ends at the stop, the kinetic energy there is lost.
  double theta_new = theta_ + dtheta;
  bool impact = false;
  if (theta_new > max_rad_ || theta_new < min_rad_) {
    theta_new = std::clamp(theta_new, min_rad_, max_rad_);
    dtheta = theta_new - theta_;
    impact = true;
  }
  e_friction_ += p_.coulomb_nm * std::fabs(dtheta) + p_.viscous_nm_s_per_rad * v_ * dtheta;
  e_gear_ += (tau_m - tau_out) * dtheta;
  e_load_ += r * load_nm_ * dtheta;
  if (impact) {
    e_impact_ += std::max(0.0, 0.5 * m * v_ * v_ + (tau_a + tau_f) * dtheta);
    v_new = 0.0;
    stuck_ = true;
  }
  theta_ = theta_new;
  v_ = v_new;
  t_ += h;
}

}  // namespace digitus::plant_sim
