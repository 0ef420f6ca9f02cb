#include "digitus/bus/topics.hpp"

namespace digitus::bus {
namespace {

constexpr std::int64_t kTs = 10 * kMs;  // default control period (ARCHITECTURE.md section 3)

Qos control_stream() {  // DDS-NOTES.md: control streams best effort, keep last 1
  Qos q;
  q.reliability = Reliability::kBestEffort;
  q.depth = 1;
  q.deadline_ns = 2 * kTs;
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
  Qos command = control_stream();
  command.lease_ns = 100 * kMs;
  return {{
      {TypeId::kEmgFrame, "emg/frames", "digitus::msg::EmgFrame", false, emg},
      {TypeId::kGraspIntent, "intent/grasp", "digitus::msg::GraspIntent", false, grasp},
      // Best effort on purpose: each window repeats 64 future set points, so a lost window is
      // covered by the previous one, while a reliable retransmission would arrive late.
      {TypeId::kTrajectoryWindow, "trajectory/window", "digitus::msg::TrajectoryWindow", true,
       control_stream()},
      {TypeId::kMotorCommand, "finger/command", "digitus::msg::MotorCommand", true, command},
      {TypeId::kFingerState, "finger/state", "digitus::msg::FingerState", true, control_stream()},
      {TypeId::kActuation, "plant/actuation", "digitus::msg::Actuation", false,
       reliable_last(false)},
      {TypeId::kEncoderSample, "plant/encoder", "digitus::msg::EncoderSample", false,
       reliable_last(false)},
      {TypeId::kSimClock, "sim/clock", "digitus::msg::SimClock", false, reliable_last(false)},
      {TypeId::kNodeStatus, "system/status", "digitus::msg::NodeStatus", true, reliable_last(true)},
      {TypeId::kGatewayStatus, "system/gateway", "digitus::msg::GatewayStatus", false,
       reliable_last(true)},
      {TypeId::kEmergencyStop, "system/estop", "digitus::msg::EmergencyStop", false,
       reliable_last(true)},
  }};
}

}  // namespace

const std::array<TopicInfo, kTypeCount>& topic_table() {
  static const std::array<TopicInfo, kTypeCount> table = make_table();
  return table;
}

const TopicInfo& topic_info(TypeId t) { return topic_table()[static_cast<std::size_t>(t)]; }

std::optional<TypeId> find_topic(std::string_view name) {
  for (const auto& row : topic_table())
    if (row.name == name) return row.type;
  return std::nullopt;
}

}  // namespace digitus::bus
