#pragma once
// Machine stalls: times when a CPU did not run at all, which no scheduling inside the machine
// can prevent (docs/realtime.md "Machine stalls"). On this project's machines (virtual, 2
// vCPUs) the host sometimes stops one or both vCPUs for milliseconds: a SCHED_FIFO 99 thread
// that sleeps 1 ms then wakes up to 30 ms late on both CPUs at once, while the guest's trace
// shows the interrupted task "running" across its timers.
//
// StallWatch runs one thread per online CPU, pinned to it, at SCHED_FIFO 99 when permitted:
// it sleeps to absolute 1 ms deadlines and records every wake-up later than a threshold as a
// stall [due, woke] of that CPU. Cost: one ~5 us wake-up per ms per CPU. Without the
// privilege it runs at the launcher's own policy, and its stalls are then only a hint (the
// report says so).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace digitus::launch {

struct Stall {
  int cpu = 0;
  std::uint64_t due_ns = 0;   ///< when the watch thread should have woken (CLOCK_MONOTONIC)
  std::uint64_t woke_ns = 0;  ///< when it did
  [[nodiscard]] double ms() const { return static_cast<double>(woke_ns - due_ns) * 1e-6; }
};

struct StallWatchOptions {
  double period_s = 0.001;      ///< wake-up period of each watch thread
  double threshold_s = 0.002;   ///< a wake-up later than this is a stall
  std::size_t capacity = 4096;  ///< stalls kept per CPU (preallocated; more are only counted)

  /// The watch for a run at sample time `ts`: it must see every stall that can delay a command
  /// past its tick, and the report excuses only stalls of at least Ts/2. So it wakes every
  /// min(1 ms, Ts/2) and records wake-ups later than min(2 ms, Ts/2): at 100 Hz 1 ms and 2 ms
  /// (as before), at 1 kHz 0.5 ms and 0.5 ms. Throws ConfigError for a ts not finite or <= 0.
  static StallWatchOptions for_sample_time(double ts);
};

class StallWatch {
 public:
  explicit StallWatch(StallWatchOptions options = {});
  ~StallWatch();
  StallWatch(const StallWatch&) = delete;
  StallWatch& operator=(const StallWatch&) = delete;

  void start();
  void stop();
  /// The stalls seen so far, ordered by due time (all CPUs).
  [[nodiscard]] std::vector<Stall> stalls() const;
  /// True when every watch thread runs at SCHED_FIFO 99 (its stalls are the machine's).
  [[nodiscard]] bool conclusive() const { return conclusive_.load(); }
  /// {"watch": "SCHED_FIFO 99, 2 CPUs" | "...not permitted...", "conclusive", "threshold_ms",
  ///  "count", "max_ms", "total_ms", "dropped", "stalls": [{"cpu", "t_s", "ms"}]} with t_s from
  /// run_start_ns.
  [[nodiscard]] nlohmann::json report(std::uint64_t run_start_ns) const;

 private:
  void watch(int cpu) noexcept;

  StallWatchOptions options_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> conclusive_{true};
  mutable std::mutex mu_;
  std::vector<std::vector<Stall>> per_cpu_;
  std::vector<std::uint64_t> dropped_;
  int cpus_ = 0;
};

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
