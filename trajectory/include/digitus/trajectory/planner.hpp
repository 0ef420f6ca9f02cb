#pragma once
// The trajectory planner: turns grasp requests into per-finger set-point timelines and fills
// preview windows w(k), w(k+1), ..., w(k+n-1) for the finger controllers (GPC with future
// information, paper §4.2: 20 future samples). No clocks: time is passed in (t = tick * ts).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "digitus/trajectory/fingers.hpp"
#include "digitus/trajectory/grasp_library.hpp"
#include "digitus/trajectory/profile.hpp"

namespace digitus::trajectory {

/// Planner settings (validate() names the bad field).
struct PlannerConfig {
  LimitArray limits = kDefaultLimits;  ///< set points are clamped to these at every sample
  /// A replan starts from the planned set point (continuous) unless the measured angle is
  /// further than this from it (a finger blocked by an object): then from the measurement.
  double replan_tolerance_deg = 5.0;
  /// The same while the finger is mid-transition at t_start, where a tracking lag of a few
  /// degrees is normal: larger, so a mid-motion replan keeps the set point continuous.
  double replan_tolerance_moving_deg = 20.0;
  FingerArray initial_deg{};  ///< hold position before the first request
  void validate() const;      ///< throws ConfigError
};

/// Planner config with the library's joint limits.
PlannerConfig planner_config_for(const GraspLibrary& library);

/// Outcome of a request.
enum class [[nodiscard]] RequestStatus{
    kStarted,       ///< a new transition was planned from a held state
    kReplanned,     ///< a transition in progress at t_start was replaced (from its state)
    kSameGrasp,     ///< the grasp is already the active/pending one: nothing changed
    kUnknownGrasp,  ///< no such grasp (index out of range or unknown name): nothing changed
    kInvalidInput,  ///< non-finite time or measurement: nothing changed
};
std::string_view to_string(RequestStatus s) noexcept;

/// Bits describing one finger's window (WindowFlags::bits).
enum class WindowFlag : std::uint32_t {
  kHolding = 1u << 0,          ///< no motion anywhere in the window
  kMoving = 1u << 1,           ///< the finger is in a transition at the window's first sample
  kPending = 1u << 2,          ///< a transition starts later inside the window (preview)
  kReplanned = 1u << 3,        ///< the segment in force at the first sample came from a replan
  kClamped = 1u << 4,          ///< some value was clamped to the joint limits
  kInvalidArgument = 1u << 5,  ///< bad finger, ts <= 0, n < 1 or null out: nothing written
};

/// Result of TrajectoryPlanner::window().
struct [[nodiscard]] WindowFlags {
  std::uint32_t bits = 0;
  [[nodiscard]] constexpr bool has(WindowFlag f) const noexcept {
    return (bits & static_cast<std::uint32_t>(f)) != 0;
  }
  constexpr void set(WindowFlag f) noexcept { bits |= static_cast<std::uint32_t>(f); }
  [[nodiscard]] constexpr bool ok() const noexcept { return !has(WindowFlag::kInvalidArgument); }
};

/// Per-finger timelines of segments. request() and window() never throw nor allocate: the
/// timeline is a fixed ring of kCapacity segments per finger.
class TrajectoryPlanner {
 public:
  static constexpr std::size_t kCapacity = 16;  ///< segments kept per finger
  static constexpr std::size_t kNoGrasp = static_cast<std::size_t>(-1);

  /// Validates `config` (ConfigError). Keeps a reference to `library`, which must outlive it.
  TrajectoryPlanner(const GraspLibrary& library, const PlannerConfig& config);

  /// Moves to grasp `grasp` (library index) from t_start (s). Everything planned at or after
  /// t_start is replaced; before t_start the previous plan stands, so a request for a future
  /// t_start is visible in the windows before it starts. Each finger starts from its planned
  /// state at t_start, or from `measured_deg` when that is further than the replan tolerance.
  /// A request for the grasp already requested last is a no-op (kSameGrasp).
  RequestStatus request(std::size_t grasp, double t_start,
                        const FingerArray& measured_deg) noexcept;
  /// By name or alias ("rest"); no allocation.
  RequestStatus request(std::string_view grasp, double t_start,
                        const FingerArray& measured_deg) noexcept;
  /// Without a measurement: every finger starts from its planned state at t_start (used for
  /// requests issued ahead of time, e.g. by a script with lookahead).
  RequestStatus request_planned(std::size_t grasp, double t_start) noexcept;

  /// Fills out[i] = w(tick + i), i = 0..n-1, with w at t = (tick + i) * ts.
  WindowFlags window(std::size_t finger, std::int64_t tick, double ts, int n,
                     double* out) const noexcept;
  /// Planned set point (clamped) and its derivatives for one finger at time t; a bad finger
  /// gives a zero state.
  [[nodiscard]] MotionState state(std::size_t finger, double t) const noexcept;

  /// The grasp requested last (kNoGrasp before the first request).
  [[nodiscard]] std::size_t active_grasp() const noexcept { return active_grasp_; }
  /// Time at which every finger has reached the last requested grasp.
  [[nodiscard]] double settle_time() const noexcept;
  [[nodiscard]] const PlannerConfig& config() const noexcept { return config_; }
  [[nodiscard]] const GraspLibrary& library() const noexcept { return library_; }
  /// Back to a hold at `deg` with no grasp requested.
  void reset(const FingerArray& deg) noexcept;

 private:
  struct Entry {
    double from = 0.0;  ///< time from which this segment is in force
    Segment seg;
    bool replanned = false;
  };
  struct Timeline {
    std::array<Entry, kCapacity> entries{};
    std::size_t count = 0;  ///< entries[0..count) sorted by `from`; entries[0] from -inf
    [[nodiscard]] const Entry& in_force(double t) const noexcept;
    void push(const Entry& e) noexcept;  ///< drops entries from >= e.from; oldest if full
  };

  RequestStatus request_impl(std::size_t grasp, double t_start,
                             const FingerArray* measured) noexcept;

  const GraspLibrary& library_;
  PlannerConfig config_;
  std::array<Timeline, kFingerCount> timelines_{};
  std::size_t active_grasp_ = kNoGrasp;
};

}  // namespace digitus::trajectory
