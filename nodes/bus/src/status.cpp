#include "digitus/bus/status.hpp"

#include <cstdio>

namespace digitus::bus {

const char* to_string(StatusKind k) {
  switch (k) {
    case StatusKind::kPublicationMatched:
      return "publication_matched";
    case StatusKind::kSubscriptionMatched:
      return "subscription_matched";
    case StatusKind::kOfferedDeadlineMissed:
      return "offered_deadline_missed";
    case StatusKind::kRequestedDeadlineMissed:
      return "requested_deadline_missed";
    case StatusKind::kLivelinessLost:
      return "liveliness_lost";
    case StatusKind::kLivelinessChanged:
      return "liveliness_changed";
    case StatusKind::kSampleLost:
      return "sample_lost";
    case StatusKind::kSampleRejected:
      return "sample_rejected";
    case StatusKind::kOfferedIncompatibleQos:
      return "offered_incompatible_qos";
    case StatusKind::kRequestedIncompatibleQos:
      return "requested_incompatible_qos";
    case StatusKind::kCount:
      break;
  }
  return "unknown";
}

void StatusCounters::record(const StatusEvent& e, const char* topic, bool writer_side) {
  const auto i = static_cast<std::size_t>(e.kind);
  if (i >= kStatusKindCount) return;
  const std::int32_t change = e.change > 0 ? e.change : (e.change < 0 ? 0 : 1);
  if (e.kind == StatusKind::kPublicationMatched || e.kind == StatusKind::kSubscriptionMatched) {
    matched_.store(e.current, std::memory_order_release);
    counts_[i].fetch_add(1, std::memory_order_acq_rel);
  } else if (e.kind == StatusKind::kLivelinessChanged) {
    alive_.store(e.current, std::memory_order_release);
    counts_[i].fetch_add(1, std::memory_order_acq_rel);
  } else {
    counts_[i].fetch_add(static_cast<std::uint64_t>(change), std::memory_order_acq_rel);
  }
  if (e.kind == StatusKind::kOfferedIncompatibleQos ||
      e.kind == StatusKind::kRequestedIncompatibleQos) {
    // Never silent: the one log line the bus writes by itself.
    std::fprintf(stderr, "digitus::bus: %s of topic '%s': incompatible QoS, policy %s\n",
                 writer_side ? "writer" : "reader", topic, e.policy);
  }
  if (callback_) callback_(e);
}

}  // namespace digitus::bus
