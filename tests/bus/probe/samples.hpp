#pragma once
// Deterministic test samples: every field of every type is a function of (key, seq), so a
// reader in another process (or vendor) can rebuild what the writer must have sent and
// compare field by field. Bounded sequences are filled to their bound.
#include <cstdint>
#include <string>

#include "digitus/bus/messages.hpp"
#include "digitus/bus/topics.hpp"

namespace digitus::bus::testing {

/// Keys written per topic: 6 fingers on per-finger topics, 3 node names on system/status.
inline int key_count(TypeId t) {
  if (t == TypeId::kNodeStatus) return 3;
  return topic_info(t).keyed ? static_cast<int>(kFingerCount) : 1;
}

inline void fill(EmgFrame& m, int, std::uint64_t s) {
  m.channels = 8;
  m.samples = 64;
  m.sample_rate_hz = 1000.0F;
  m.data.size = kMaxEmgValues;
  for (std::size_t i = 0; i < kMaxEmgValues; ++i)
    m.data[i] = static_cast<float>(s % 97) + 0.25F * static_cast<float>(i);
}
inline void fill(GraspIntent& m, int, std::uint64_t s) {
  m.grasp_id = static_cast<std::uint16_t>(s % 7);
  (void)m.grasp_name.assign("grasp_" + std::to_string(s % 7));
  m.confidence = 0.5F;
  m.strength = 0.25F;
  (void)m.source.assign("probe");
}
inline void fill(TrajectoryWindow& m, int k, std::uint64_t s) {
  m.finger = static_cast<std::uint8_t>(k);
  m.tick = s;
  m.dt = 0.01;
  m.setpoints_deg.size = kMaxWindow;
  for (std::size_t i = 0; i < kMaxWindow; ++i)
    m.setpoints_deg[i] = 10.0 * k + 0.5 * static_cast<double>(i) + static_cast<double>(s);
}
inline void fill(MotorCommand& m, int k, std::uint64_t s) {
  m.finger = static_cast<std::uint8_t>(k);
  m.tick = s;
  m.duty_pct = k - 50.5 + static_cast<double>(s % 10);
  m.controller_id = 100U + static_cast<std::uint32_t>(k);
}
inline void fill(FingerState& m, int k, std::uint64_t s) {
  m.finger = static_cast<std::uint8_t>(k);
  m.tick = s;
  m.position_deg = 1.5 * k + static_cast<double>(s);
  m.velocity_deg_s = -static_cast<double>(s);
  m.current_a = 0.125 * k;
  m.applied_duty_pct = -0.25 * static_cast<double>(s % 400);
}
inline void fill(Actuation& m, int, std::uint64_t s) {
  m.tick = s;
  for (std::size_t i = 0; i < kFingerCount; ++i)
    m.duty_pct[i] = 10.0 * static_cast<double>(i) - 25.0 + static_cast<double>(s % 5);
  m.flags = static_cast<std::uint32_t>(s % 4);
}
inline void fill(EncoderSample& m, int, std::uint64_t s) {
  m.tick = s;
  for (std::size_t i = 0; i < kFingerCount; ++i) {
    m.counts[i] = -1000 * static_cast<std::int32_t>(i) + static_cast<std::int32_t>(s % 1000);
    m.current_a[i] = 0.5 * static_cast<double>(i);
  }
}
inline void fill(SimClock& m, int, std::uint64_t s) {
  m.tick = s;
  m.sim_time_s = 0.01 * static_cast<double>(s);
}
inline void fill(NodeStatus& m, int k, std::uint64_t s) {
  (void)m.node.assign("node_" + std::to_string(k));
  m.mode = static_cast<std::uint8_t>(s % 5);
  m.step_median_us = 1.5;
  m.step_p99_us = 2.5;
  m.step_max_us = 3.5 + static_cast<double>(s % 3);
  m.deadline_misses = s;
  (void)m.text.assign("status text " + std::to_string(s));
}
inline void fill(GatewayStatus& m, int, std::uint64_t s) {
  for (std::size_t i = 0; i < kFingerCount; ++i) m.mode[i] = static_cast<std::uint8_t>((i + s) % 3);
  m.stale_commands = s;
  m.invalid_commands = s + 1;
  m.deadline_misses = s + 2;
  m.liveliness_losses = s + 3;
  m.clamped_commands = s + 4;
}
inline void fill(EmergencyStop& m, int, std::uint64_t s) {
  m.engaged = (s % 2) == 1;
  (void)m.source.assign("probe");
  (void)m.reason.assign("reason " + std::to_string(s));
}

/// The key index of a received sample (finger, or K of "node_K"), -1 when unexpected.
template <class T>
int key_of(const T& m) {
  if constexpr (std::is_same_v<T, NodeStatus>) {
    const auto v = m.node.view();
    if (v.size() != 6 || v.substr(0, 5) != "node_") return -1;
    return v[5] - '0';
  } else if constexpr (std::is_same_v<T, TrajectoryWindow> || std::is_same_v<T, MotorCommand> ||
                       std::is_same_v<T, FingerState>) {
    return m.finger;
  } else {
    return 0;
  }
}

template <class T>
T make_sample(int key, std::uint64_t seq) {
  T m{};
  m.seq = seq;
  fill(m, key, seq);
  return m;
}

}  // namespace digitus::bus::testing
