#pragma once
// Communication status events of a writer or reader: counted always, optionally handed to a
// callback. Callbacks run on a DDS thread: keep them short, never block.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace digitus::bus {

enum class StatusKind : std::uint8_t {
  kPublicationMatched,       ///< writer: a reader (un)matched; `current` = matched readers
  kSubscriptionMatched,      ///< reader: a writer (un)matched; `current` = matched writers
  kOfferedDeadlineMissed,    ///< writer did not write an instance within the deadline
  kRequestedDeadlineMissed,  ///< reader got no sample of an instance within the deadline
  kLivelinessLost,           ///< writer failed to assert its liveliness
  kLivelinessChanged,        ///< reader: a writer became alive / not alive
  kSampleLost,
  kSampleRejected,
  kOfferedIncompatibleQos,    ///< `policy` names the policy
  kRequestedIncompatibleQos,  ///< `policy` names the policy
  kCount
};
inline constexpr std::size_t kStatusKindCount = static_cast<std::size_t>(StatusKind::kCount);

const char* to_string(StatusKind k);

/// One status event. `total` is the vendor's cumulative count, `change` the increment.
struct StatusEvent {
  StatusKind kind = StatusKind::kCount;
  std::int32_t total = 0;
  std::int32_t change = 0;
  std::int32_t current = 0;    ///< matched count, or alive writers for kLivelinessChanged
  std::int32_t not_alive = 0;  ///< kLivelinessChanged: writers not alive
  const char* policy = "";     ///< incompatible QoS: the policy name
  /// kLivelinessChanged: the writer whose liveliness changed last (SampleInfo::writer's id),
  /// and the change of the alive count (< 0: that writer is no longer alive).
  std::uint64_t writer = 0;
  std::int32_t alive_change = 0;
};

using StatusCallback = std::function<void(const StatusEvent&)>;

/// Lock-free counters of every status kind, readable from any thread.
class StatusCounters {
 public:
  /// Number of events of a kind (sum of `change`).
  std::uint64_t count(StatusKind k) const {
    return counts_[static_cast<std::size_t>(k)].load(std::memory_order_acquire);
  }
  /// Current matched peers (readers for a writer, writers for a reader).
  std::int32_t matched() const { return matched_.load(std::memory_order_acquire); }
  /// Reader: writers currently alive.
  std::int32_t alive_writers() const { return alive_.load(std::memory_order_acquire); }

  /// Called by the backends: counts, logs incompatible QoS, forwards to the callback.
  void record(const StatusEvent& e, const char* topic, bool writer_side);
  void set_callback(StatusCallback cb) { callback_ = std::move(cb); }

 private:
  std::array<std::atomic<std::uint64_t>, kStatusKindCount> counts_{};
  std::atomic<std::int32_t> matched_{0};
  std::atomic<std::int32_t> alive_{0};
  StatusCallback callback_;
};

}  // namespace digitus::bus
