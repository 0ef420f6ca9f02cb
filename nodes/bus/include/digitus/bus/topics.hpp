#pragma once
// The topic table, defined once: name, type, key and default QoS of every Digitus topic
// (ARCHITECTURE.md section 7, DDS-NOTES.md "control streams best effort, keep last 1").
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "digitus/bus/messages.hpp"
#include "digitus/bus/qos.hpp"

namespace digitus::bus {

/// One id per message of messages.def, in its order (the topic table's order).
enum class TypeId : std::uint8_t {
#define DIGITUS_MESSAGE(Name) k##Name,
#include "digitus/bus/messages.def"
  kCount
};
inline constexpr std::size_t kTypeCount = static_cast<std::size_t>(TypeId::kCount);

/// One row of the topic table.
struct TopicInfo {
  TypeId type;
  std::string_view name;       ///< DDS topic name
  std::string_view type_name;  ///< IDL type name, identical in both vendors
  bool keyed;
  Qos qos;  ///< default QoS for a control period of 10 ms
  /// A control stream: deadline and lease scale with the sample time (topic_qos).
  bool follows_ts = false;
};

/// Control streams (trajectory/window, finger/command, finger/state): deadline 2 Ts per
/// instance; finger/command's liveliness lease 10 Ts, at least kMinLeaseNs (Fast DDS asserts
/// automatic liveliness every lease / 2 from its own timer thread, and this kernel's timer
/// wake-ups have a 2-3 ms worst case: a 10 ms lease at 1 kHz would be lost to one late wake-up).
inline constexpr std::int64_t kControlDeadlineTs = 2;
inline constexpr std::int64_t kCommandLeaseTs = 10;
inline constexpr std::int64_t kMinLeaseNs = 20 * kMs;

/// intent/grasp (EXCLUSIVE ownership): liveliness lease and deadline of the topic table.
/// The classifier node publishes one GraspIntent per window increment (50 ms at 20 Hz), also
/// when the decision does not change (a rejected window re-sends the held decision), so the
/// offered deadline of three increments holds while EMG flows. Fast DDS 2.9 moves exclusive
/// ownership away from a dead writer at the *reader's* missed deadline, Cyclone DDS at the
/// lease (docs/bus.md): both are in the table so that every reader fails over quickly.
inline constexpr std::int64_t kGraspLeaseNs = 200 * kMs;
inline constexpr std::int64_t kGraspDeadlineNs = 150 * kMs;

/// The table, indexed by TypeId.
const std::array<TopicInfo, kTypeCount>& topic_table();
const TopicInfo& topic_info(TypeId t);
/// The topic's default QoS for a run at sample time ts_s: the table's row with the deadline
/// and lease of a control stream derived from ts_s (others unchanged). Writers and readers
/// take it from their participant's sample_time_s.
Qos topic_qos(TypeId t, double ts_s);
/// QoS for a reader that only observes (monitor, digitus-topic): the table's row without a
/// requested deadline or lease, so it matches writers of any rate.
Qos listen_qos(TypeId t);
/// Row of a topic by DDS name; nullopt when unknown.
std::optional<TypeId> find_topic(std::string_view name);

/// Maps a message struct to its TypeId.
template <class T>
struct TypeOf;
#define DIGITUS_MESSAGE(Name)                      \
  template <>                                      \
  struct TypeOf<Name> {                            \
    static constexpr TypeId kId = TypeId::k##Name; \
  };
#include "digitus/bus/messages.def"

/// Calls f(T{}) with a value of the message struct of a TypeId (f's result is returned; an id
/// out of range gets the last type, as the table never holds one).
template <class F>
decltype(auto) visit_type(TypeId id, F&& f) {
  switch (id) {
#define DIGITUS_MESSAGE(Name) \
  case TypeId::k##Name:       \
    return f(Name{});
#include "digitus/bus/messages.def"
    default:
      break;
  }
  return f(EmergencyStop{});
}

}  // namespace digitus::bus
