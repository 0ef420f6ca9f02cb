#pragma once
// The simulated finger: a nonlinear physical plant for the controllers to fight with
// (docs/plant_sim.md). Not the linear model: stiction holds it, gravity depends on posture and
// angle, the linkage changes the transmission, end stops are inelastic, the encoder quantizes
// to 360/250 deg. Per-cycle methods never throw and never allocate.
#include <cstdint>
#include <string_view>

#include "digitus/plant_sim/params.hpp"

namespace digitus::plant_sim {

/// theta(s)/d(s) = K / (s (tau s + 1)): shaft angle in degrees per percent duty.
struct LinearApprox {
  double gain_deg_per_s_per_pct = 0.0;  ///< K: steady shaft speed per % duty
  double tau_s = 0.0;                   ///< mechanical time constant
};

/// Outcome of one step(); the step always runs (with the sanitized input).
enum class [[nodiscard]] StepStatus{
    kOk,
    kDutyClamped,  ///< |duty| > 100: clamped to +-100
    kInvalidDuty,  ///< duty NaN/inf: 0 % applied (the safe state)
    kInvalidDt,    ///< dt NaN, inf or <= 0: no time advanced
};
std::string_view to_string(StepStatus s);

/// Deterministic Gaussian source (splitmix64 + Box-Muller): same seed, same numbers on
/// every platform (std::normal_distribution is implementation-defined).
class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed = 1) : state_(seed) {}
  double gaussian();

 private:
  std::uint64_t next_u64();
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// One DoF. Electrical: L di/dt = d V_b - (R + d^2 R_s) i - Ke N dtheta/dt (averaged PWM,
/// integrated exactly over each substep). Mechanical (output shaft): M(theta) theta'' =
/// gear torque + gravity + load + viscous + Coulomb/stiction, with inelastic end stops.
class Finger {
 public:
  /// Validates p (ConfigError naming the field) and resets to rest at 0 deg.
  explicit Finger(FingerParams p = {}, Posture posture = Posture::kPalmPerpendicular,
                  std::uint64_t seed = 1);

  /// At rest at angle_deg (clamped to the end stops), zero current, energy counters zeroed,
  /// noise restarted from the seed. The encoder is homed: 0 counts = 0 deg.
  void reset(double angle_deg = 0.0);
  /// Holds duty (percent, clamped to +-100; positive closes, i.e. theta grows) for dt_s
  /// (zero-order hold), integrating in ceil(dt/step_s) equal substeps. Never throws, never
  /// allocates.
  StepStatus step(double duty_pct, double dt_s) noexcept;

  /// Encoder angle: counts * 360 / counts_per_turn (noise, if any, is added before quantizing).
  [[nodiscard]] double measured_deg() const noexcept;
  [[nodiscard]] std::int64_t encoder_counts() const noexcept { return counts_; }
  [[nodiscard]] double true_deg() const noexcept;        ///< shaft angle theta
  [[nodiscard]] double flexion_deg() const noexcept;     ///< phi(theta) through the linkage
  [[nodiscard]] double velocity_deg_s() const noexcept;  ///< shaft speed
  [[nodiscard]] double current_a() const noexcept { return i_; }  ///< motor current
  [[nodiscard]] double time_s() const noexcept { return t_; }
  [[nodiscard]] bool stuck() const noexcept { return stuck_; }  ///< held by stiction/end stop

  // Energy book (J), since reset. energy_j() - regenerated_j() = d(kinetic + potential +
  // magnetic) + friction + copper + gear + impact losses (checked by the tests).
  /// Electrical energy drawn from the battery (integral of max(V_b * i_batt, 0)).
  [[nodiscard]] double energy_j() const noexcept { return e_drawn_; }
  /// Energy returned to the battery while braking/back-driven (integral of max(-P_b, 0)).
  /// Regeneration is credited to the battery (a synchronous H-bridge returns it); energy_j()
  /// does not net it out, so it is what a battery gauge without charge counting would bill.
  [[nodiscard]] double regenerated_j() const noexcept { return e_regen_; }
  [[nodiscard]] double friction_loss_j() const noexcept {
    return e_friction_;
  }                                                                          ///< Coulomb+viscous
  [[nodiscard]] double copper_loss_j() const noexcept { return e_copper_; }  ///< R and R_s
  [[nodiscard]] double gear_loss_j() const noexcept { return e_gear_; }
  [[nodiscard]] double impact_loss_j() const noexcept { return e_impact_; }  ///< end stops
  /// Work done on the finger by the external load torque (enters the energy balance).
  [[nodiscard]] double load_work_j() const noexcept { return e_load_; }
  [[nodiscard]] double kinetic_j() const noexcept;
  [[nodiscard]] double potential_j() const noexcept;  ///< gravity, 0 at phi = 0
  [[nodiscard]] double magnetic_j() const noexcept;   ///< L i^2 / 2

  /// External torque at the finger joint, N m; positive acts in the closing direction.
  void set_load_torque(double nm) noexcept { load_nm_ = nm; }
  void set_posture(Posture p) noexcept { posture_ = p; }
  [[nodiscard]] Posture posture() const noexcept { return posture_; }
  [[nodiscard]] const FingerParams& params() const noexcept { return p_; }

  /// The physics linearized (L, Coulomb friction, gravity, supply resistance ignored; linkage
  /// at the mid-range angle, forward gear efficiency): K = eta N Kt V / (100 R c),
  /// tau = M / c, c = eta N^2 Kt Ke / R + b.
  [[nodiscard]] LinearApprox linear_approx() const noexcept;

  /// Gravity torque at the joint (about phi, N m, positive closes) for the current posture.
  [[nodiscard]] double gravity_joint_nm(double phi_rad) const noexcept;
  /// Linkage: phi(theta) and dphi/dtheta, radians.
  [[nodiscard]] double phi_of(double theta_rad) const noexcept;
  [[nodiscard]] double ratio_of(double theta_rad) const noexcept;

 private:
  struct ElectricalStep {
    double d, h, r_eff, tau_e, a, g, q;
  };
  void substep(const ElectricalStep& e) noexcept;
  void update_encoder() noexcept;
  [[nodiscard]] double inertia(double theta_rad) const noexcept;

  FingerParams p_;
  Posture posture_;
  std::uint64_t seed_;
  NoiseSource noise_;
  double min_rad_, max_rad_, span_rad_;
  double theta_ = 0.0, v_ = 0.0, i_ = 0.0, t_ = 0.0;  // rad, rad/s, A, s
  bool stuck_ = true;
  double load_nm_ = 0.0;
  std::int64_t counts_ = 0;
  double e_drawn_ = 0, e_regen_ = 0, e_friction_ = 0, e_copper_ = 0, e_gear_ = 0, e_impact_ = 0;
  double e_load_ = 0;
};

}  // namespace digitus::plant_sim
