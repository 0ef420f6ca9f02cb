#include "digitus/launch/stall_watch.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "digitus/node/realtime.hpp"

namespace digitus::launch {

nlohmann::json stall_report(const StallWatch& watch, std::uint64_t run_start_ns) {
  const std::vector<Stall> all = watch.stalls();
  nlohmann::json list = nlohmann::json::array();
  double max_ms = 0, total_ms = 0;
  for (const auto& s : all) {
    max_ms = std::max(max_ms, s.ms());
    total_ms += s.ms();
    list.push_back(
        {{"cpu", s.cpu},
         {"t_s",
          s.due_ns > run_start_ns ? static_cast<double>(s.due_ns - run_start_ns) * 1e-9 : 0.0},
         {"ms", s.ms()}});
  }
  const std::uint64_t dropped = watch.dropped();
  const bool c = watch.conclusive();
  const node::KernelPreemption kp = node::kernel_preemption();
  char every[48];
  std::snprintf(every, sizeof every, " CPUs), wake-ups every %g ms",
                watch.options().period_s * 1e3);
  return {{"watch", c ? "SCHED_FIFO 99, one pinned thread per CPU (" + std::to_string(watch.cpus()) +
                            every
                      : "SCHED_FIFO 99 not permitted: the launcher's own scheduling (a hint "
                        "only)"},
          {"conclusive", c},
          // What a stall can also be on this machine: kernel work a woken real-time thread
          // must wait for when the kernel does not preempt (docs/realtime.md).
          {"kernel_preemption", kp.model},
          {"kernel_preemption_source", kp.source},
          {"threshold_ms", watch.options().threshold_s * 1e3},
          {"count", all.size()},
          {"max_ms", max_ms},
          {"total_ms", total_ms},
          {"dropped", dropped},
          {"stalls", list}};
}

bool overlaps_stall(const std::vector<Stall>& stalls, std::uint64_t from_ns, std::uint64_t to_ns,
                    std::uint64_t before_ns, std::uint64_t after_ns, std::uint64_t min_ns,
                    std::uint64_t window_ns) {
  // `stalls` is ordered by due time (StallWatch::stalls); a run starts at each stall i and
  // takes every later stall of the same CPU that starts within window_ns of stall i.
  for (std::size_t i = 0; i < stalls.size(); ++i) {
    const Stall& first = stalls[i];
    std::uint64_t lost = 0, end = first.woke_ns;
    for (std::size_t j = i; j < stalls.size() && stalls[j].due_ns <= first.due_ns + window_ns;
         ++j) {
      if (stalls[j].cpu != first.cpu) continue;
      lost += stalls[j].woke_ns - stalls[j].due_ns;
      end = std::max(end, stalls[j].woke_ns);
    }
    if (lost < min_ns) continue;
    const std::uint64_t a = first.due_ns > before_ns ? first.due_ns - before_ns : 0;
    const std::uint64_t b = end + after_ns;
    if (from_ns <= b && to_ns >= a) return true;
  }
  return false;
}

bool miss_in_stall(const std::vector<Stall>& stalls, std::uint64_t state_ns,
                   std::uint64_t ts_ns) {
  return overlaps_stall(stalls, state_ns, state_ns + ts_ns, ts_ns, 2 * ts_ns, ts_ns / 2, ts_ns);
}

bool safe_in_stall(const std::vector<Stall>& stalls, std::uint64_t safe_ns,
                   std::uint64_t ts_ns) {
  return overlaps_stall(stalls, safe_ns - std::min<std::uint64_t>(safe_ns, 3 * ts_ns), safe_ns,
                        0, 0, ts_ns, 2 * ts_ns);
}

}  // namespace digitus::launch
