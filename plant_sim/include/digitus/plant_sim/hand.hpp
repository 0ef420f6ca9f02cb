#pragma once
// Six simulated DoF (five flexions + thumb abduction) with per-finger parameters.
#include <array>
#include <cstdint>

#include "digitus/plant_sim/finger.hpp"
#include "digitus/plant_sim/params.hpp"

namespace digitus::plant_sim {

/// The simulated hand. Finger i uses params.fingers[i] with the hand-wide supply and step;
/// finger i's noise seed is seed + i. Each finger has its own supply channel: there is no
/// shared battery sag between fingers.
class Hand {
 public:
  /// Validates params (ConfigError naming fingers.<name>.<field>); all fingers at rest at 0.
  explicit Hand(const HandParams& params = default_hand_params(), std::uint64_t seed = 1);

  /// Every finger at rest at angles_deg[i].
  void reset(const std::array<double, kNumFingers>& angles_deg = {});
  /// Holds duty[i] (percent) on finger i for dt_s. Returns the first non-ok status (all
  /// fingers are stepped regardless). Never throws, never allocates.
  StepStatus step(const std::array<double, kNumFingers>& duty_pct, double dt_s) noexcept;

  void set_posture(Posture p) noexcept;
  [[nodiscard]] Posture posture() const noexcept { return posture_; }
  void set_load_torque(std::size_t id, double nm) noexcept;

  [[nodiscard]] const Finger& finger(std::size_t id) const { return fingers_.at(id); }
  [[nodiscard]] Finger& finger(std::size_t id) { return fingers_.at(id); }
  [[nodiscard]] std::array<double, kNumFingers> measured_deg() const noexcept;
  [[nodiscard]] std::array<std::int64_t, kNumFingers> encoder_counts() const noexcept;
  [[nodiscard]] std::array<double, kNumFingers> current_a() const noexcept;
  /// Sum of the fingers' energy_j() (drawn from the battery).
  [[nodiscard]] double energy_j() const noexcept;
  [[nodiscard]] const HandParams& params() const noexcept { return params_; }

 private:
  HandParams params_;
  Posture posture_;
  std::array<Finger, kNumFingers> fingers_;
};

}  // namespace digitus::plant_sim
