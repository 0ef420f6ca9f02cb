#include "digitus/trajectory/planner.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::trajectory {
namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kSamePositionDeg = 1e-9;  // below this a "transition" is a hold
}  // namespace

void PlannerConfig::validate() const {
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    const std::string name(kFingerNames[f]);
    const auto& l = limits[f];
    if (!std::isfinite(l.min_deg) || !std::isfinite(l.max_deg) || !(l.max_deg > l.min_deg)) {
      throw ConfigError("PlannerConfig.limits." + name + ": need finite min_deg < max_deg, got [" +
                        std::to_string(l.min_deg) + ", " + std::to_string(l.max_deg) + "]");
    }
    if (!std::isfinite(initial_deg[f])) {
      throw ConfigError("PlannerConfig.initial_deg." + name + " must be finite");
    }
  }
  if (!(replan_tolerance_deg >= 0.0)) {
    throw ConfigError(
        "PlannerConfig.replan_tolerance_deg must be >= 0 (inf = never replan "
        "from the measurement)");
  }
  if (!(replan_tolerance_moving_deg >= 0.0)) {
    throw ConfigError(
        "PlannerConfig.replan_tolerance_moving_deg must be >= 0 (inf = never replan from the "
        "measurement mid-motion)");
  }
}

PlannerConfig planner_config_for(const GraspLibrary& library) {
  PlannerConfig c;
  c.limits = library.limits();
  return c;
}

std::string_view to_string(RequestStatus s) noexcept {
  switch (s) {
    case RequestStatus::kStarted:
      return "started";
    case RequestStatus::kReplanned:
      return "replanned";
    case RequestStatus::kSameGrasp:
      return "same_grasp";
    case RequestStatus::kUnknownGrasp:
      return "unknown_grasp";
    case RequestStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

const TrajectoryPlanner::Entry& TrajectoryPlanner::Timeline::in_force(double t) const noexcept {
  for (std::size_t i = count; i-- > 1;) {
    if (entries[i].from <= t) {
      return entries[i];
    }
  }
  return entries[0];
}

void TrajectoryPlanner::Timeline::push(const Entry& e) noexcept {
  // A new plan from e.from on supersedes everything planned at or after it.
  while (count > 1 && entries[count - 1].from >= e.from) {
    --count;
  }
  if (count == kCapacity) {
    // Forget the oldest; the next one becomes the base (in force from -inf).
    for (std::size_t i = 1; i < count; ++i) {
      entries[i - 1] = entries[i];
    }
    --count;
    entries[0].from = kNegInf;
  }
  entries[count++] = e;
}

TrajectoryPlanner::TrajectoryPlanner(const GraspLibrary& library, const PlannerConfig& config)
    : library_(library), config_(config) {
  config_.validate();
  reset(config_.initial_deg);
}

void TrajectoryPlanner::reset(const FingerArray& deg) noexcept {
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    auto& tl = timelines_[f];
    const double x =
        std::isfinite(deg[f]) ? config_.limits[f].clamp(deg[f]) : config_.limits[f].min_deg;
    tl.entries[0] = Entry{kNegInf, Segment::hold(x), false};
    tl.count = 1;
  }
  active_grasp_ = kNoGrasp;
}

RequestStatus TrajectoryPlanner::request(std::size_t grasp, double t_start,
                                         const FingerArray& measured_deg) noexcept {
  return request_impl(grasp, t_start, &measured_deg);
}

RequestStatus TrajectoryPlanner::request(std::string_view grasp, double t_start,
                                         const FingerArray& measured_deg) noexcept {
  const auto idx = library_.find(grasp);
  if (!idx) {
    return RequestStatus::kUnknownGrasp;
  }
  return request_impl(*idx, t_start, &measured_deg);
}

RequestStatus TrajectoryPlanner::request_planned(std::size_t grasp, double t_start) noexcept {
  return request_impl(grasp, t_start, nullptr);
}

RequestStatus TrajectoryPlanner::request_impl(std::size_t grasp, double t_start,
                                              const FingerArray* measured) noexcept {
  if (grasp >= library_.size()) {
    return RequestStatus::kUnknownGrasp;
  }
  if (!std::isfinite(t_start)) {
    return RequestStatus::kInvalidInput;
  }
  if (measured) {
    for (double m : *measured) {
      if (!std::isfinite(m)) {
        return RequestStatus::kInvalidInput;
      }
    }
  }
  if (grasp == active_grasp_) {
    return RequestStatus::kSameGrasp;
  }

  const GraspSpec& spec = library_.grasps()[grasp];  // bounds checked above
  bool any_moving = false;
  for (std::size_t f = 0; f < kFingerCount; ++f) {
    auto& tl = timelines_[f];
    const JointLimits& lim = config_.limits[f];
    const Entry& current = tl.in_force(t_start);
    const bool moving = current.seg.moving_at(t_start);
    any_moving = any_moving || moving;

    // Start state: the plan at t_start (continuous), or the measurement when the finger is
    // far from its set point (blocked by an object, or pushed).
    MotionState start = current.seg.at(t_start);
    start.pos = lim.clamp(start.pos);
    bool from_measured = false;
    const double tolerance =
        moving ? config_.replan_tolerance_moving_deg : config_.replan_tolerance_deg;
    if (measured && std::fabs((*measured)[f] - start.pos) > tolerance) {
      start = MotionState{lim.clamp((*measured)[f]), 0.0, 0.0};
      from_measured = true;
    }
    const double target = lim.clamp(spec.target_deg[f]);  // library limits may be wider
    const double delay = spec.delay_s[f];
    const bool in_motion = !from_measured && (start.vel != 0.0 || start.acc != 0.0);

    Segment seg;
    if (in_motion && spec.profile == Profile::kMinimumJerk) {
      // Replan mid-motion: start now from the planned position, velocity and acceleration
      // (C2-continuous); the finger's delay is folded into the transition time.
      seg = Segment::from_state(Profile::kMinimumJerk, start, target, t_start,
                                delay + spec.duration_s);
    } else if (!in_motion && std::fabs(target - start.pos) < kSamePositionDeg) {
      seg = Segment::hold(target);
    } else {
      // From rest (or a linear profile): hold the start position over the delay, then ramp.
      // A linear ramp is continuous in position only.
      seg = Segment::from_state(spec.profile, MotionState{start.pos, 0.0, 0.0}, target,
                                t_start + delay, spec.duration_s);
    }
    tl.push(Entry{t_start, seg, moving});
  }
  active_grasp_ = grasp;
  return any_moving ? RequestStatus::kReplanned : RequestStatus::kStarted;
}

MotionState TrajectoryPlanner::state(std::size_t finger, double t) const noexcept {
  if (finger >= kFingerCount) {
    return {};
  }
  MotionState s = timelines_[finger].in_force(t).seg.at(t);
  s.pos = config_.limits[finger].clamp(s.pos);
  return s;
}

WindowFlags TrajectoryPlanner::window(std::size_t finger, std::int64_t tick, double ts, int n,
                                      double* out) const noexcept {
  WindowFlags flags;
  if (finger >= kFingerCount || !(ts > 0.0) || !std::isfinite(ts) || n < 1 || out == nullptr) {
    flags.set(WindowFlag::kInvalidArgument);
    return flags;
  }
  const Timeline& tl = timelines_[finger];
  const JointLimits& lim = config_.limits[finger];
  bool moving_first = false, pending = false;
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(tick + i) * ts;
    const Entry& e = tl.in_force(t);
    const double raw = e.seg.at(t).pos;
    const double v = lim.clamp(raw);
    if (v != raw) {
      flags.set(WindowFlag::kClamped);
    }
    out[i] = v;
    const bool moving = e.seg.moving_at(t);
    if (i == 0) {
      moving_first = moving;
      if (e.replanned) {
        flags.set(WindowFlag::kReplanned);
      }
    } else if (moving && !moving_first) {
      pending = true;
    }
  }
  if (moving_first) {
    flags.set(WindowFlag::kMoving);
  }
  if (pending) {
    flags.set(WindowFlag::kPending);
  }
  if (!moving_first && !pending) {
    flags.set(WindowFlag::kHolding);
  }
  return flags;
}

double TrajectoryPlanner::settle_time() const noexcept {
  double t = kNegInf;
  for (const auto& tl : timelines_) {
    const Entry& last = tl.entries[tl.count - 1];
    const double end = last.seg.end_time() > last.from ? last.seg.end_time() : last.from;
    t = end > t ? end : t;
  }
  return t;
}

}  // namespace digitus::trajectory
