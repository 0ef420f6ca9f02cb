#include "digitus/trajectory/generator.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "digitus/common/error.hpp"

namespace digitus::trajectory {
namespace {
double lookahead_of(const GeneratorConfig& c) {
  return c.script_lookahead_s >= 0.0 ? c.script_lookahead_s : (c.window - 1) * c.ts;
}
}  // namespace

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
                                         std::vector<ScriptEvent> script)
    : config_((config.validate(), config)),
      planner_(library, config.planner),
      script_(std::move(script), lookahead_of(config)) {
  measured_ = config_.planner.initial_deg;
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
  }
  return status;
}

}  // namespace digitus::trajectory
