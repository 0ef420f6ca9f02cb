#pragma once
// The six degrees of freedom of the hand, their names and joint limits (docs/trajectory.md).
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "digitus/common/fingers.hpp"

namespace digitus::trajectory {

/// Number of DoF, names and ids: the common table (digitus/common/fingers.hpp).
using digitus::kFingerCount;
using digitus::kFingerNames;

/// Finger ids as on the bus (docs/architecture.md, "Data flow").
enum class Finger : std::size_t {
  kThumb = 0,
  kIndex = 1,
  kMiddle = 2,
  kRing = 3,
  kLittle = 4,
  kThumbAbduction = 5,
};

/// The id of a finger name, or nullopt for an unknown name.
constexpr std::optional<std::size_t> finger_index(std::string_view name) noexcept {
  return digitus::find_finger(name);
}

/// "thumb, index, middle, ring, little, thumb_abduction" (for error messages).
constexpr const char* finger_name_list() noexcept { return digitus::kFingerNameList; }

/// Joint range in degrees (0 = open); set points never leave [min_deg, max_deg].
struct JointLimits {
  double min_deg = 0.0;
  double max_deg = 110.0;
  [[nodiscard]] constexpr double clamp(double x) const noexcept {
    return x < min_deg ? min_deg : (x > max_deg ? max_deg : x);
  }
  [[nodiscard]] constexpr bool contains(double x) const noexcept {
    return x >= min_deg && x <= max_deg;
  }
};

/// Per-DoF angles or limits, indexed by finger id.
using FingerArray = std::array<double, kFingerCount>;
using LimitArray = std::array<JointLimits, kFingerCount>;

/// Default limits, matching the end stops of the simulated hand (plant_sim/config):
/// thumb 0..90, index/middle/ring 0..110, little 0..100, thumb_abduction 0..90 deg.
inline constexpr LimitArray kDefaultLimits = {JointLimits{0.0, 90.0},  JointLimits{0.0, 110.0},
                                              JointLimits{0.0, 110.0}, JointLimits{0.0, 110.0},
                                              JointLimits{0.0, 100.0}, JointLimits{0.0, 90.0}};

}  // namespace digitus::trajectory
