#pragma once
// Set-point profiles: piecewise-linear set points through (time, angle) breakpoints, held
// before the first and after the last. The offline scenarios (sim/) define their references
// this way, and `digitus-trajectory --setpoints FILE` replays such a file instead of planning
// grasps, so a reference-following experiment (the paper's seed ramp, section 4.2) sees on the
// bus exactly the set points it sees offline: both evaluate Breakpoints::at().
//
// File format (CSV, docs/trajectory-node.md): a header "time_s,<finger>[,<finger>...]" naming
// fingers of the hand, then one row per breakpoint: time in s (>= 0, strictly increasing) and
// one finite angle in deg per named finger; '#' starts a comment. Fingers the file does not
// name follow the grasp planner as usual.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "digitus/trajectory/fingers.hpp"

namespace digitus::trajectory {

/// Piecewise-linear set point through (time s, angle deg) breakpoints; held outside them.
struct Breakpoints {
  std::vector<std::pair<double, double>> points;
  /// The set point at time t. Never throws nor allocates; 0 when there are no points.
  [[nodiscard]] double at(double t) const noexcept;
};

/// Per finger, the breakpoints a set-point file gives (nullopt: the finger is not named).
struct SetpointProfile {
  std::array<std::optional<Breakpoints>, kFingerCount> fingers;
  [[nodiscard]] bool empty() const noexcept;
};

/// Parses set-point CSV text; errors (ConfigError) name `where`:line, the column and what is
/// allowed.
SetpointProfile parse_setpoints(const std::string& text, const std::string& where = "<setpoints>");
/// Reads a set-point file (FileError if unreadable).
SetpointProfile load_setpoints(const std::string& path);
/// The CSV text of one reference for the named fingers (ids), full double precision.
std::string to_setpoints_csv(const Breakpoints& reference, const std::vector<std::size_t>& fingers);

}  // namespace digitus::trajectory
