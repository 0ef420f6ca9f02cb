#include "digitus/trajectory/generator.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"

namespace digitus::trajectory {
namespace {
double lookahead_of(const GeneratorConfig& c) {
  return c.script_lookahead_s >= 0.0 ? c.script_lookahead_s : (c.window - 1) * c.ts;
}

std::string line_of(const std::string& where, const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? where + ":" + std::to_string(m.line + 1) : where;
}

double number(const YAML::Node& n, const std::string& where, const std::string& key) {
  char* end = nullptr;
  const std::string s = n.IsScalar() ? n.Scalar() : std::string();
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || !std::isfinite(x)) {
    throw ConfigError(line_of(where, n) + ": " + key + " must be a finite number");
  }
  return x;
}
}  // namespace

GeneratorConfig generator_config_from_yaml(const std::string& text, const GraspLibrary& library,
                                           const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  GeneratorConfig c = make_generator_config(library);
  if (root.IsNull()) {
    return c;
  }
  if (!root.IsMap()) {
    throw ConfigError(where + ": the trajectory config must be a mapping");
  }
  for (const auto& kv : root) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    const std::string loc = line_of(where, kv.second);
    try {
      if (k == "ts") {
        c.ts = number(kv.second, where, k);
      } else if (k == "window") {
        const double w = number(kv.second, where, k);
        if (w != std::floor(w) || w < 1 || w > kMaxWindow) {
          throw ConfigError("window = " + kv.second.Scalar() + " is out of range; allowed " +
                            "an integer in [1, " + std::to_string(kMaxWindow) + "]");
        }
        c.window = static_cast<int>(w);
      } else if (k == "min_confidence") {
        c.min_confidence = number(kv.second, where, k);
      } else if (k == "script_lookahead_s") {
        c.script_lookahead_s = number(kv.second, where, k);
      } else if (k == "replan_tolerance_deg") {
        c.planner.replan_tolerance_deg = number(kv.second, where, k);
      } else if (k == "replan_tolerance_moving_deg") {
        c.planner.replan_tolerance_moving_deg = number(kv.second, where, k);
      } else if (k == "initial_deg") {
        if (!kv.second.IsMap()) {
          throw ConfigError("initial_deg must be a mapping finger -> deg");
        }
        for (const auto& f : kv.second) {
          const std::string name = f.first.IsScalar() ? f.first.Scalar() : std::string("?");
          const auto id = finger_index(name);
          if (!id) {
            throw ConfigError("unknown finger '" + name +
                              "' in initial_deg; allowed: " + finger_name_list());
          }
          const double x = number(f.second, where, "initial_deg." + name);
          const JointLimits& l = c.planner.limits[*id];
          if (!l.contains(x)) {
            throw ConfigError("initial_deg." + name + " = " + f.second.Scalar() +
                              " is outside the joint limits [" + std::to_string(l.min_deg) + ", " +
                              std::to_string(l.max_deg) + "] deg");
          }
          c.planner.initial_deg[*id] = x;
        }
      } else if (k == "realtime" || k == "dispatch") {
        // The process's scheduling and step dispatch: read and checked by the node runtime
        // (nodes/runtime), like in every node's config file.
      } else {
        throw ConfigError("unknown key '" + k +
                          "'; allowed: ts, window, min_confidence, "
                          "script_lookahead_s, replan_tolerance_deg, "
                          "replan_tolerance_moving_deg, initial_deg, realtime, dispatch");
      }
      c.validate();
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      // number() already names the line; the others get it here.
      throw ConfigError(msg.rfind(where, 0) == 0 ? msg : loc + ": " + msg);
    }
  }
  return c;
}

GeneratorConfig load_generator_config(const std::string& path, const GraspLibrary& library) {
  std::ifstream in(path);
  if (!in) {
    throw FileError("cannot open trajectory config '" + path + "'");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return generator_config_from_yaml(ss.str(), library, path);
}

void GeneratorConfig::validate() const {
  if (!(ts >= 1e-3 && ts <= 1.0)) {
    throw ConfigError("ts = " + std::to_string(ts) + " s is out of range; allowed [0.001, 1]");
  }
  if (window < 1 || window > kMaxWindow) {
    throw ConfigError("window = " + std::to_string(window) + " is out of range; allowed [1, " +
                      std::to_string(kMaxWindow) + "] (w(k) plus future set points)");
  }
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0)) {
    throw ConfigError("min_confidence = " + std::to_string(min_confidence) +
                      " is out of range; allowed [0, 1]");
  }
  if (!std::isfinite(script_lookahead_s)) {
    throw ConfigError("script_lookahead_s must be finite (< 0 = (window - 1) * ts)");
  }
  planner.validate();
}

GeneratorConfig make_generator_config(const GraspLibrary& library) {
  GeneratorConfig c;
  c.planner = planner_config_for(library);
  return c;
}

std::string_view to_string(TickStatus s) noexcept {
  switch (s) {
    case TickStatus::kOk:
      return "ok";
    case TickStatus::kIntentIgnored:
      return "intent_ignored";
    case TickStatus::kUnknownGrasp:
      return "unknown_grasp";
    case TickStatus::kInvalidState:
      return "invalid_state";
  }
  return "unknown";
}

TrajectoryGenerator::TrajectoryGenerator(const GraspLibrary& library, const GeneratorConfig& config,
                                         std::vector<ScriptEvent> script, SetpointProfile setpoints)
    : config_((config.validate(), config)),
      planner_(library, config.planner),
      script_(std::move(script), lookahead_of(config)),
      setpoints_(std::move(setpoints)) {
  measured_ = config_.planner.initial_deg;
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    if (!setpoints_.fingers[f]) continue;
    const JointLimits& lim = config_.planner.limits[f];
    for (const auto& [t, v] : setpoints_.fingers[f]->points)
      if (v < lim.min_deg || v > lim.max_deg)
        throw ConfigError("set points: " + std::string(kFingerNames[f]) + " at " +
                          std::to_string(t) + " s is " + std::to_string(v) +
                          " deg, outside its joint limits [" + std::to_string(lim.min_deg) + ", " +
                          std::to_string(lim.max_deg) + "] deg");
  }
}

void TrajectoryGenerator::on_intent(int grasp_id, double confidence) noexcept {
  intent_pending_ = true;
  intent_grasp_ = grasp_id;
  intent_confidence_ = confidence;
}

void TrajectoryGenerator::on_state(std::size_t finger, double position_deg) noexcept {
  if (finger < kFingerCount) {
    measured_[finger] = position_deg;
    have_state_[finger] = true;
  }
}

TickStatus TrajectoryGenerator::tick(std::int64_t k, TickOutput& out) noexcept {
  const double t = static_cast<double>(k) * config_.ts;
  TickStatus status = TickStatus::kOk;
  // Fingers with no (or a non-finite) measurement use the plan: no false "blocked" replans.
  FingerArray measured{};
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    const double plan = planner_.state(f, t).pos;
    if (!have_state_[f]) {
      measured[f] = plan;
    } else if (!std::isfinite(measured_[f])) {
      measured[f] = plan;
      status = TickStatus::kInvalidState;
    } else {
      measured[f] = measured_[f];
    }
  }
  if (intent_pending_) {
    intent_pending_ = false;
    if (intent_grasp_ < 0 || static_cast<std::size_t>(intent_grasp_) >= kCanonicalGrasps.size() ||
        static_cast<std::size_t>(intent_grasp_) >= planner_.library().size()) {
      status = TickStatus::kUnknownGrasp;
    } else if (!(intent_confidence_ >= config_.min_confidence)) {
      status = TickStatus::kIntentIgnored;
    } else {
      // Canonical grasps sit at their intent ids in the library.
      // A repeated intent for the active grasp is a no-op (kSameGrasp), which is normal.
      (void)planner_.request(static_cast<std::size_t>(intent_grasp_), t, measured);
    }
  }
  (void)script_.advance(t, planner_, measured);

  out.tick = k;
  out.dt = config_.ts;
  out.n = config_.window;
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    out.flags[f] = planner_.window(f, k, config_.ts, config_.window, out.w[f].data());
    if (setpoints_.fingers[f]) {  // a replayed reference: the same expression as sim/
      bool holding = true;
      for (int i = 0; i < config_.window; ++i) {
        out.w[f][i] = setpoints_.fingers[f]->at(static_cast<double>(k + i) * config_.ts);
        holding = holding && out.w[f][i] == out.w[f][0];
      }
      out.flags[f] = WindowFlags{};
      out.flags[f].set(holding ? WindowFlag::kHolding : WindowFlag::kMoving);
    }
  }
  return status;
}

}  // namespace digitus::trajectory
