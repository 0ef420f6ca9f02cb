#pragma once
// The behaviour of the `digitus-trajectory` node as a plain class the node drives tick by tick:
// it takes the latest GraspIntent and FingerState values (from bus callbacks, via the node's
// latest-value buffers), optionally a scripted grasp sequence, and produces per tick, per
// finger, the window w(k), w(k+1), ..., w(k+n-1) of a TrajectoryWindow. No DDS, no clock.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "digitus/trajectory/fingers.hpp"
#include "digitus/trajectory/grasp_library.hpp"
#include "digitus/trajectory/planner.hpp"
#include "digitus/trajectory/script.hpp"
#include "digitus/trajectory/setpoints.hpp"

namespace digitus::trajectory {

/// Largest window a TrajectoryWindow carries (idl: set points[<=64]).
inline constexpr int kMaxWindow = 64;

/// Settings of the generator (YAML: trajectory/config/trajectory.yaml).
struct GeneratorConfig {
  double ts = 0.01;             ///< sample time, s (architecture: 10 ms default, up to 1 kHz)
  /// w(k) + 23 future set points: the controllers use 20 (paper §4.2); the other 3 let a
  /// controller that has only the window of an earlier tick (wall mode: it does not wait for
  /// this tick's) align it without losing preview (docs/finger-node.md).
  int window = 24;
  double min_confidence = 0.0;  ///< intents below this are ignored
  /// Script events are requested this long before their time; < 0: (window - 1) * ts.
  double script_lookahead_s = -1.0;
  PlannerConfig planner;  ///< limits default to the library's (see make_generator_config)
  void validate() const;  ///< throws ConfigError naming the field
};

/// Defaults with the library's joint limits.
GeneratorConfig make_generator_config(const GraspLibrary& library);

/// Generator settings from YAML (the node's config file, trajectory/config/trajectory.yaml):
/// keys ts, window, min_confidence, script_lookahead_s, replan_tolerance_deg,
/// replan_tolerance_moving_deg, initial_deg {finger: deg}; all optional, defaults as above and
/// the library's joint limits. Unknown keys and out-of-range values throw ConfigError naming
/// `where`:line, the key and the allowed range.
GeneratorConfig generator_config_from_yaml(const std::string& text, const GraspLibrary& library,
                                           const std::string& where = "<yaml>");
/// The same from a file (FileError if unreadable).
GeneratorConfig load_generator_config(const std::string& path, const GraspLibrary& library);

/// One tick's output for the six fingers.
struct TickOutput {
  std::int64_t tick = 0;
  double dt = 0.0;  ///< sample time of the set points, s
  int n = 0;        ///< values per finger in w[f][0..n)
  std::array<std::array<double, kMaxWindow>, kFingerCount> w{};
  std::array<WindowFlags, kFingerCount> flags{};
};

/// What happened to the intent consumed at a tick.
enum class [[nodiscard]] TickStatus{
    kOk,             ///< no new intent, or a new intent was planned (or repeats the active one)
    kIntentIgnored,  ///< a new intent had too low a confidence
    kUnknownGrasp,   ///< a new intent's grasp id is not in the library
    kInvalidState,   ///< a measured angle is not finite: the plan is used instead
};
std::string_view to_string(TickStatus s) noexcept;

/// Latest-value inputs, a planner, an optional script; tick() never throws nor allocates.
class TrajectoryGenerator {
 public:
  /// Validates `config`; `library` must outlive the generator. Fingers `setpoints` names
  /// replay their breakpoints (w(k + i) = at((k + i) ts)) instead of the planner's grasps;
  /// ConfigError if a breakpoint lies outside that finger's joint limits.
  TrajectoryGenerator(const GraspLibrary& library, const GeneratorConfig& config,
                      std::vector<ScriptEvent> script = {}, SetpointProfile setpoints = {});

  /// Latest GraspIntent (grasp id as on the bus: kCanonicalGrasps order). Taken at the next tick.
  void on_intent(int grasp_id, double confidence) noexcept;
  /// Latest measured angle of one finger (FingerState.position), deg.
  void on_state(std::size_t finger, double position_deg) noexcept;
  /// Computes tick k (t = k ts): consumes a pending intent, advances the script, fills `out`.
  TickStatus tick(std::int64_t k, TickOutput& out) noexcept;

  [[nodiscard]] const TrajectoryPlanner& planner() const noexcept { return planner_; }
  [[nodiscard]] const GeneratorConfig& config() const noexcept { return config_; }
  [[nodiscard]] bool script_finished() const noexcept { return script_.finished(); }

 private:
  GeneratorConfig config_;
  TrajectoryPlanner planner_;
  ScriptedIntent script_;
  SetpointProfile setpoints_;
  FingerArray measured_{};
  std::array<bool, kFingerCount> have_state_{};
  bool intent_pending_ = false;
  int intent_grasp_ = 0;
  double intent_confidence_ = 0.0;
};

}  // namespace digitus::trajectory
