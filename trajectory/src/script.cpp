#include "digitus/trajectory/script.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "digitus/common/csv.hpp"
#include "digitus/common/error.hpp"

namespace digitus::trajectory {
namespace {

bool parse_time(const std::string& s, double& t) {
  char* end = nullptr;
  t = std::strtod(s.c_str(), &end);
  return !s.empty() && end != s.c_str() && *end == '\0' && std::isfinite(t);
}

void add_event(std::vector<ScriptEvent>& events, const std::string& loc, double t,
               const std::string& grasp, int line, const GraspLibrary& library) {
  if (t < 0.0) {
    throw ConfigError(loc + ": time " + std::to_string(t) + " s is negative; allowed >= 0");
  }
  if (!events.empty() && !(t > events.back().t_s)) {
    throw ConfigError(loc + ": time " + std::to_string(t) + " s is not after the previous event (" +
                      std::to_string(events.back().t_s) + " s, line " +
                      std::to_string(events.back().line) + "); times must strictly increase");
  }
  const auto idx = library.find(grasp);
  if (!idx) {
    throw ConfigError(loc + ": unknown grasp '" + grasp + "'; known: " + library.name_list());
  }
  events.push_back(ScriptEvent{t, *idx, line});
}

std::vector<ScriptEvent> parse_csv(const std::string& text, const GraspLibrary& library,
                                   const std::string& where) {
  std::vector<ScriptEvent> events;
  csv::Options opt;
  opt.comments = true;
  opt.header = false;  // optional: "time_s,grasp" (or t, time) as the first row
  csv::Table tab;
  try {
    tab = csv::parse(text, where, opt);
  } catch (const DataError& e) {
    throw ConfigError(e.what());  // a script is configuration: one error type for it
  }
  bool first_content = true;
  for (const csv::Row& r : tab.rows) {
    const std::string loc = where + ":" + std::to_string(r.line);
    if (r.cells.size() != 2) {
      std::string got;
      for (const auto& c : r.cells) got += (got.empty() ? "" : ",") + csv::visible(c);
      throw ConfigError(loc + ": expected 'time_s,grasp' (two comma-separated fields), got '" +
                        got + "'");
    }
    const std::string& ts = r.cells[0];
    const std::string& grasp = r.cells[1];
    double t = 0.0;
    if (!parse_time(ts, t)) {
      if (first_content && (ts == "time_s" || ts == "t" || ts == "time")) {
        first_content = false;  // header line
        continue;
      }
      throw ConfigError(tab.at(r.line, r.columns[0]) + "time '" + csv::visible(ts) +
                        "' is not a number (seconds)");
    }
    first_content = false;
    add_event(events, loc, t, grasp, static_cast<int>(r.line), library);
  }
  return events;
}

std::vector<ScriptEvent> parse_yaml(const std::string& text, const GraspLibrary& library,
                                    const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  std::vector<ScriptEvent> events;
  if (!root || root.IsNull()) {
    return events;
  }
  if (!root.IsSequence()) {
    throw ConfigError(where + ": a script is a sequence of {t: <s>, grasp: <name>} entries");
  }
  for (const auto& item : root) {
    const int line = item.Mark().line + 1;
    const std::string loc = where + ":" + std::to_string(line);
    if (!item.IsMap()) {
      throw ConfigError(loc + ": expected {t: <s>, grasp: <name>}");
    }
    bool have_t = false, have_g = false;
    double t = 0.0;
    std::string grasp;
    for (const auto& kv : item) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
      if (k == "t") {
        if (!kv.second.IsScalar() || !parse_time(kv.second.Scalar(), t)) {
          throw ConfigError(loc + ": t must be a number (seconds)");
        }
        have_t = true;
      } else if (k == "grasp") {
        if (!kv.second.IsScalar()) {
          throw ConfigError(loc + ": grasp must be a name");
        }
        grasp = kv.second.Scalar();
        have_g = true;
      } else {
        throw ConfigError(loc + ": unknown key '" + k + "'; allowed: t, grasp");
      }
    }
    if (!have_t || !have_g) {
      throw ConfigError(loc + ": both t and grasp are required");
    }
    add_event(events, loc, t, grasp, line, library);
  }
  return events;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::vector<ScriptEvent> parse_script(const std::string& text, ScriptFormat format,
                                      const GraspLibrary& library, const std::string& where) {
  return format == ScriptFormat::kCsv ? parse_csv(text, library, where)
                                      : parse_yaml(text, library, where);
}

std::vector<ScriptEvent> load_script(const std::string& path, const GraspLibrary& library) {
  ScriptFormat format;
  if (ends_with(path, ".csv")) {
    format = ScriptFormat::kCsv;
  } else if (ends_with(path, ".yaml") || ends_with(path, ".yml")) {
    format = ScriptFormat::kYaml;
  } else {
    throw ConfigError("script '" + path +
                      "': unknown format; allowed extensions .csv, .yaml, .yml");
  }
  std::ifstream in(path);
  if (!in) {
    throw FileError("cannot open script '" + path + "'");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_script(ss.str(), format, library, path);
}

ScriptedIntent::ScriptedIntent(std::vector<ScriptEvent> events, double lookahead_s)
    : events_(std::move(events)), lookahead_s_(lookahead_s) {
  if (!(lookahead_s_ >= 0.0) || !std::isfinite(lookahead_s_)) {
    throw ConfigError("ScriptedIntent lookahead_s must be finite and >= 0");
  }
}

int ScriptedIntent::advance(double now, TrajectoryPlanner& planner,
                            const FingerArray& measured_deg) noexcept {
  int issued = 0;
  while (next_ < events_.size() && events_[next_].t_s <= now + lookahead_s_) {
    const ScriptEvent& e = events_[next_];
    // Ahead of time the measurement says nothing about the state at e.t_s: plan from the plan.
    const RequestStatus st = e.t_s > now ? planner.request_planned(e.grasp, e.t_s)
                                         : planner.request(e.grasp, e.t_s, measured_deg);
    (void)
        st;  // kSameGrasp (a repeated grasp) is fine; the others cannot happen for a parsed script
    ++next_;
    ++issued;
  }
  return issued;
}

}  // namespace digitus::trajectory
