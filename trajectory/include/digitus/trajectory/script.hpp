#pragma once
// Scripted grasp sequences, so the trajectory node runs without a classifier (--script FILE).
// Two formats, one event per line, times in seconds from the start, strictly increasing:
//   CSV  (.csv):        "time_s,grasp" lines; '#' comments; an optional "time_s,grasp" header
//   YAML (.yaml/.yml):  a sequence of {t: 2.5, grasp: power} maps
// Parse errors throw ConfigError naming file:line and what is allowed.
#include <cstddef>
#include <string>
#include <vector>

#include "digitus/trajectory/fingers.hpp"
#include "digitus/trajectory/grasp_library.hpp"
#include "digitus/trajectory/planner.hpp"

namespace digitus::trajectory {

/// One scripted grasp change: at t_s, go to library grasp `grasp`.
struct ScriptEvent {
  double t_s = 0.0;
  std::size_t grasp = 0;  ///< library index
  int line = 0;           ///< 1-based source line, for logs
};

/// Script text format (see the file comment).
enum class ScriptFormat { kCsv, kYaml };

/// Parses script text; grasp names are checked against `library`.
std::vector<ScriptEvent> parse_script(const std::string& text, ScriptFormat format,
                                      const GraspLibrary& library,
                                      const std::string& where = "<script>");
/// Reads a script file; the format comes from the extension (.csv, .yaml, .yml).
std::vector<ScriptEvent> load_script(const std::string& path, const GraspLibrary& library);

/// Feeds a script to a planner as time passes. Events are requested `lookahead_s` before
/// their time (with t_start = their time) so the preview window shows them before they start;
/// an event still in the future is planned from the planner's own state, one already due from
/// the measured angles.
class ScriptedIntent {
 public:
  ScriptedIntent(std::vector<ScriptEvent> events, double lookahead_s);

  /// Requests every event with t_s <= now + lookahead not yet issued. Returns how many were
  /// issued. Never throws nor allocates.
  int advance(double now, TrajectoryPlanner& planner, const FingerArray& measured_deg) noexcept;
  [[nodiscard]] bool finished() const noexcept { return next_ >= events_.size(); }
  [[nodiscard]] const std::vector<ScriptEvent>& events() const noexcept { return events_; }
  [[nodiscard]] double lookahead() const noexcept { return lookahead_s_; }
  void rewind() noexcept { next_ = 0; }

 private:
  std::vector<ScriptEvent> events_;
  double lookahead_s_;
  std::size_t next_ = 0;
};

}  // namespace digitus::trajectory
