#include "digitus/bus/topics.hpp"

#include <algorithm>

namespace digitus::bus {
namespace {

constexpr std::int64_t kTs = 10 * kMs;  // default control period (ARCHITECTURE.md section 3)

Qos control_stream() {  // DDS-NOTES.md: control streams best effort, keep last 1
  Qos q;
  q.reliability = Reliability::kBestEffort;
  q.depth = 1;
  q.deadline_ns = kControlDeadlineTs * kTs;
  return q;
}
Qos reliable_last(bool transient) {
  Qos q;
  q.reliability = Reliability::kReliable;
  q.durability = transient ? Durability::kTransientLocal : Durability::kVolatile;
  q.depth = 1;
  return q;
}

std::array<TopicInfo, kTypeCount> make_table() {
  Qos emg;
  emg.depth = 4;
  Qos grasp = reliable_last(true);
  grasp.ownership = Ownership::kExclusive;
  grasp.lease_ns = kGraspLeaseNs;        // a dead primary classifier is replaced within ~lease
  grasp.deadline_ns = kGraspDeadlineNs;  // Fast DDS hands ownership over at a missed deadline
  Qos touch;
  touch.reliability = Reliability::kBestEffort;
  touch.depth = 1;
  Qos model_command = reliable_last(false);
  model_command.depth = 8;
  Qos command = control_stream();
  command.lease_ns = kCommandLeaseTs * kTs;
  return {{
      {TypeId::kEmgFrame, "emg/frames", "digitus::msg::EmgFrame", false, emg, false},
      {TypeId::kGraspIntent, "intent/grasp", "digitus::msg::GraspIntent", false, grasp, false},
      // Best effort on purpose: each window repeats 64 future set points, so a lost window is
      // covered by the previous one, while a reliable retransmission would arrive late.
      {TypeId::kTrajectoryWindow, "trajectory/window", "digitus::msg::TrajectoryWindow", true,
       control_stream(), true},
      {TypeId::kMotorCommand, "finger/command", "digitus::msg::MotorCommand", true, command, true},
      {TypeId::kFingerState, "finger/state", "digitus::msg::FingerState", true, control_stream(),
       true},
      {TypeId::kActuation, "plant/actuation", "digitus::msg::Actuation", false,
       reliable_last(false), false},
      {TypeId::kEncoderSample, "plant/encoder", "digitus::msg::EncoderSample", false,
       reliable_last(false), false},
      {TypeId::kSimClock, "sim/clock", "digitus::msg::SimClock", false, reliable_last(false),
       false},
      {TypeId::kNodeStatus, "system/status", "digitus::msg::NodeStatus", true, reliable_last(true),
       false},
      {TypeId::kGatewayStatus, "system/gateway", "digitus::msg::GatewayStatus", false,
       reliable_last(true), false},
      // Best effort, keep last 1, volatile, no deadline: a sensor stream at Ts where only the
      // newest value matters (a lost sample is replaced one tick later, a retransmission would
      // be stale); no deadline because a hand without touch data (reply variant 3) or between
      // replies is not a fault, and its readers only observe.
      {TypeId::kHandTouch, "hand/touch", "digitus::msg::HandTouch", false, touch, false},
      {TypeId::kEmergencyStop, "system/estop", "digitus::msg::EmergencyStop", false,
       reliable_last(true), false},
      // A command, not a stream: reliable so a request is not lost, volatile so a node that
      // starts later never acts on an old one, keep last 8 so requests in a burst all arrive.
      {TypeId::kModelCommand, "system/model", "digitus::msg::ModelCommand", false, model_command,
       false},
  }};
}

}  // namespace

const std::array<TopicInfo, kTypeCount>& topic_table() {
  static const std::array<TopicInfo, kTypeCount> table = make_table();
  return table;
}

const TopicInfo& topic_info(TypeId t) { return topic_table()[static_cast<std::size_t>(t)]; }

Qos topic_qos(TypeId t, double ts_s) {
  const TopicInfo& row = topic_info(t);
  Qos q = row.qos;
  if (!row.follows_ts) return q;
  const auto ts_ns = static_cast<std::int64_t>(ts_s * 1e9 + 0.5);
  if (q.deadline_ns != kInfinite) q.deadline_ns = kControlDeadlineTs * ts_ns;
  if (q.lease_ns != kInfinite) q.lease_ns = std::max(kCommandLeaseTs * ts_ns, kMinLeaseNs);
  return q;
}

Qos listen_qos(TypeId t) {
  Qos q = topic_info(t).qos;
  q.deadline_ns = kInfinite;
  q.lease_ns = kInfinite;
  return q;
}

std::optional<TypeId> find_topic(std::string_view name) {
  for (const auto& row : topic_table())
    if (row.name == name) return row.type;
  return std::nullopt;
}

}  // namespace digitus::bus
