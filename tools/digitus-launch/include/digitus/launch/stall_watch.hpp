#pragma once
// Machine stalls in the launcher's report: the watch itself is node::StallWatch
// (digitus/node/stall_watch.hpp: one SCHED_FIFO 99 thread per CPU, which the gateway uses
// too); here are its report and the rules by which a stall explains a deadline miss or a SAFE
// transition (docs/realtime.md "Machine stalls").
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/node/stall_watch.hpp"

namespace digitus::launch {

using node::Stall;
using node::StallWatch;
using node::StallWatchOptions;

/// {"watch": "SCHED_FIFO 99, 2 CPUs" | "...not permitted...", "conclusive", "threshold_ms",
///  "count", "max_ms", "total_ms", "dropped", "stalls": [{"cpu", "t_s", "ms"}]} with t_s from
/// run_start_ns.
nlohmann::json stall_report(const StallWatch& watch, std::uint64_t run_start_ns);

/// True when [from_ns, to_ns] overlaps a stall of one CPU of at least min_ns, widened by
/// `before_ns` and `after_ns`. With `window_ns` > 0 the stalls of one CPU that start within
/// window_ns of each other count together: a host that throttles the machine stops each vCPU
/// for 4-5 ms every 6 ms (seen on 2026-12-22), which loses more than one 10 ms tick though no
/// single stall is that long. A single stall of at least min_ns counts as before.
bool overlaps_stall(const std::vector<Stall>& stalls, std::uint64_t from_ns, std::uint64_t to_ns,
                    std::uint64_t before_ns, std::uint64_t after_ns, std::uint64_t min_ns,
                    std::uint64_t window_ns = 0);

/// The one rule by which a machine stall explains a deadline miss (the launcher's monitor, the
/// stack tests' digitus-stack-stall-watch): a stall of at least Ts/2 (or stalls of one CPU
/// adding up to Ts/2 within Ts) during [state, state + Ts] (the command delayed), or up to
/// 2 Ts before the state (after the stall the late tick and the next arrive together: the
/// controller acts on the newest, skipping one). `state_ns`: when the tick's state was written.
bool miss_in_stall(const std::vector<Stall>& stalls, std::uint64_t state_ns, std::uint64_t ts_ns);

/// ... and a SAFE transition at `safe_ns` (its GatewayStatus stamp: the gateway publishes one
/// at once): within 3 Ts after a stall of at least Ts, or stalls of one CPU that add up to Ts
/// within 2 Ts: the gateway's 2 Ts deadline expired while the machine did not run.
bool safe_in_stall(const std::vector<Stall>& stalls, std::uint64_t safe_ns, std::uint64_t ts_ns);

}  // namespace digitus::launch
