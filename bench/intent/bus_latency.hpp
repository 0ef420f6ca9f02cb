#pragma once
// The bus part of digitus-bench-intent: latency from the last EMG sample of a window (the
// EmgFrame that completes it is written) to the GraspIntent arriving at a reader, across two
// processes: this one plays EMG and listens, a forked child runs digitus::node::IntentNode.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/intent/recording.hpp"

namespace digitus::bench {

struct BusLatencyResult {
  std::vector<double> latency_us;  ///< one per GraspIntent received
};

/// Forks a child running IntentNode on `model` (vendor, domain), plays `stream` at its rate
/// in frames of 10 samples for up to `seconds`, and collects now - GraspIntent.stamp_ns.
/// Call before any DDS participant exists in this process (fork safety).
BusLatencyResult measure_bus_latency(const nlohmann::json& model, const intent::Recording& stream,
                                     const std::string& vendor, int domain, double seconds);

}  // namespace digitus::bench
