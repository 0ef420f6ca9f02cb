#pragma once
// Gesture -> grasp mapping: the classes a user trains become the trajectory node's grasps.
// YAML (intent/config/gesture_grasp_map.yaml):
//   gestures:
//     - {label: 1, gesture: rest, grasp: open}
//     - {label: 2, gesture: fist, grasp: power}
// The label marked with grasp `open` and gesture `rest` is the rest class.
#include <optional>
#include <string>
#include <vector>

namespace digitus::intent {

/// The grasps the trajectory node knows; ids are stable (they go on the bus).
enum class Grasp : int {
  kOpen = 0,
  kPower = 1,
  kSpherical = 2,
  kTripod = 3,
  kPinch = 4,
  kLateral = 5,
  kHook = 6,
  kPoint = 7
};
inline constexpr int kGraspCount = 8;

const char* grasp_name(Grasp g) noexcept;
/// "open", "power", ... and "rest" (= open); nullopt for an unknown name.
std::optional<Grasp> grasp_from_name(const std::string& name);

struct GestureEntry {
  int label = 0;
  std::string gesture;
  Grasp grasp = Grasp::kOpen;
};

class GraspMap {
 public:
  GraspMap() = default;
  explicit GraspMap(std::vector<GestureEntry> entries);
  /// Throws FileError / ConfigError naming the file, entry index and field.
  static GraspMap load(const std::string& path);
  static GraspMap from_yaml(const std::string& text, const std::string& where = "grasp map");
  /// The UCI gesture set mapped as in the shipped YAML file.
  static GraspMap uci_default();
  /// Grasp of a label; nullopt when the label is not in the map. No allocation.
  [[nodiscard]] std::optional<Grasp> grasp_for(int label) const noexcept;
  /// Label of the rest gesture (gesture "rest"), or nullopt.
  [[nodiscard]] std::optional<int> rest_label() const noexcept;
  [[nodiscard]] const std::vector<GestureEntry>& entries() const noexcept { return entries_; }

 private:
  std::vector<GestureEntry> entries_;
};

}  // namespace digitus::intent
