#pragma once
// The grasp library: grasp name -> per-finger target angle, transition time, profile and
// per-finger delay, loaded from YAML (trajectory/config/grasps.yaml, also embedded as the
// default). Loading validates everything and throws ConfigError naming file:line, key and the
// allowed range; the per-cycle path only reads the result.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "digitus/trajectory/fingers.hpp"
#include "digitus/trajectory/profile.hpp"

namespace digitus::trajectory {

/// The eight grasp names of the intent side, in the order of its grasp ids (GraspIntent):
/// open 0, power 1, spherical 2, tripod 3, pinch 4, lateral 5, hook 6, point 7. The paper (§1,
/// ref. [4]) cites eight grasp types covering over 90 % of daily activities.
inline constexpr std::array<std::string_view, 8> kCanonicalGrasps = {
    "open", "power", "spherical", "tripod", "pinch", "lateral", "hook", "point"};

/// The canonical name of an intent grasp id, or "" when out of range.
std::string_view canonical_grasp_name(int id) noexcept;

/// One grasp: where every DoF goes and how.
struct GraspSpec {
  std::string name;
  FingerArray target_deg{};  ///< per-finger target angle, within the joint limits
  double duration_s = 1.0;   ///< transition time of each finger (after its delay)
  Profile profile = Profile::kMinimumJerk;
  FingerArray delay_s{};  ///< per-finger start delay after the request (>= 0)
  /// Time from the request to the last finger's arrival.
  [[nodiscard]] double total_time() const noexcept;
};

/// Validated set of grasps plus the joint limits they were checked against.
class GraspLibrary {
 public:
  /// Allowed ranges (checked at load).
  static constexpr double kMinDuration = 0.05, kMaxDuration = 10.0;  ///< s
  static constexpr double kMaxDelay = 5.0;                           ///< s

  /// The embedded default library (a copy of trajectory/config/grasps.yaml made at build time).
  static GraspLibrary defaults();
  /// Parses a YAML file; throws FileError if unreadable, ConfigError on bad content.
  static GraspLibrary load_file(const std::string& path);
  /// Parses YAML text; `where` names the source in error messages (e.g. the file path).
  static GraspLibrary from_yaml(const std::string& text, const std::string& where = "<yaml>");

  /// Index of a grasp name or alias ("rest" -> open); nullopt if unknown. No allocation.
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const noexcept;
  /// Like find() but throws ConfigError listing the known names.
  [[nodiscard]] std::size_t index_of(std::string_view name) const;
  [[nodiscard]] const GraspSpec& at(std::size_t index) const { return grasps_.at(index); }
  [[nodiscard]] std::size_t size() const noexcept { return grasps_.size(); }
  [[nodiscard]] const std::vector<GraspSpec>& grasps() const noexcept { return grasps_; }
  [[nodiscard]] const LimitArray& limits() const noexcept { return limits_; }
  /// "open, power, ..." and aliases, for messages.
  [[nodiscard]] std::string name_list() const;

 private:
  LimitArray limits_ = kDefaultLimits;
  std::vector<GraspSpec> grasps_;  ///< canonical grasps first, at their intent ids
  std::vector<std::pair<std::string, std::size_t>> aliases_;
};

}  // namespace digitus::trajectory
