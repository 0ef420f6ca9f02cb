#pragma once
// Machine stalls: times when a CPU did not run at all, which no scheduling inside the machine
// can prevent (docs/realtime.md "Machine stalls"). On this project's machines (virtual, 2
// vCPUs) the host sometimes stops one or both vCPUs for milliseconds: a SCHED_FIFO 99 thread
// that sleeps 1 ms then wakes up to 30 ms late, while the guest's trace shows no event at all
// on that CPU, not even its timer interrupts.
//
// StallWatch runs one thread per online CPU, pinned to it, at SCHED_FIFO 99 when permitted:
// it sleeps to absolute deadlines every period and takes every wake-up later than a threshold
// as a stall [due, woke] of that CPU. A thread at the highest priority preempts any user-space
// work, so a node hung in a loop does not delay it; a stopped vCPU does (and, on a kernel that
// does not preempt, kernel work holding that CPU: that delays every node on it the same way).
// Two users:
// - the launcher (and the stack tests' digitus-stack-stall-watch) keep every stall of a run
//   and explain deadline misses with them afterwards (digitus/launch/stall_watch.hpp);
// - the gateway reads the live view (not_running) and credits its deadlines with the time a
//   CPU did not run (GatewayCore::credit_stall), so a vCPU stop under a controller is not taken
//   for a dead controller.
// Cost: one ~5 us wake-up per period per CPU. Without the privilege the threads run at the
// caller's own policy, and their stalls are only a hint (conclusive() is false).
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace digitus::node {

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

  /// The launcher's watch for a run at sample time `ts`: it must see every stall that can
  /// delay a command past its tick, and the report excuses only stalls of at least Ts/2. So it
  /// wakes every min(1 ms, Ts/2) and records wake-ups later than min(2 ms, Ts/2): at 100 Hz
  /// 1 ms and 2 ms, at 1 kHz 0.5 ms and 0.5 ms. Throws ConfigError for a ts not finite or <= 0.
  static StallWatchOptions for_sample_time(double ts);
  /// The gateway's watch (live view only, capacity 0): period and threshold min(1 ms, Ts/4),
  /// so a stall is seen at most Ts/2 after it began and credited less at most that.
  static StallWatchOptions for_deadlines(double ts);
};

class StallWatch {
 public:
  explicit StallWatch(StallWatchOptions options = {});
  ~StallWatch();
  StallWatch(const StallWatch&) = delete;
  StallWatch& operator=(const StallWatch&) = delete;

  /// Starts the threads and returns once each has set its CPU and policy (conclusive() is
  /// then final).
  void start();
  void stop();
  /// The stalls kept so far, ordered by due time (all CPUs).
  [[nodiscard]] std::vector<Stall> stalls() const;
  /// Stalls not kept (a CPU's capacity full).
  [[nodiscard]] std::uint64_t dropped() const;
  /// True when every watch thread runs pinned at SCHED_FIFO 99 (its stalls are the machine's).
  [[nodiscard]] bool conclusive() const { return conclusive_.load(); }
  [[nodiscard]] int cpus() const { return cpus_; }
  [[nodiscard]] const StallWatchOptions& options() const { return options_; }

  /// The live view, from any thread, lock-free and without allocating: calls
  /// f(cpu, from_ns, to_ns) for every interval a CPU's watch thread knows its CPU did not run,
  /// less the threshold (the lateness any wake-up may have): a stall in progress at now_ns
  /// (the thread overdue: [due + threshold, now]) and the CPU's last completed stall
  /// ([due + threshold, woke]). The same stall is reported again on later calls; the caller
  /// counts each instant once (GatewayCore::credit_stall does).
  template <class F>
  void not_running(std::uint64_t now_ns, F&& f) const {
    const std::uint64_t thr = threshold_ns_;
    for (int cpu = 0; cpu < cpus_; ++cpu) {
      const LiveView v = live_[static_cast<std::size_t>(cpu)].read();
      if (v.next_due == 0) continue;  // not started
      if (v.last_woke > v.last_due + thr) f(cpu, v.last_due + thr, v.last_woke);
      if (now_ns > v.next_due + thr) f(cpu, v.next_due + thr, now_ns);
    }
  }

 private:
  struct LiveView {
    std::uint64_t next_due = 0;   ///< when the thread will wake next
    std::uint64_t last_due = 0;   ///< its last stall: due ...
    std::uint64_t last_woke = 0;  ///< ... and woke
  };
  /// One CPU's live view, written by its watch thread only (a sequence lock: the reader
  /// retries while a write is in progress).
  struct alignas(64) Live {
    std::atomic<std::uint32_t> seq{0};
    std::atomic<std::uint64_t> next_due{0}, last_due{0}, last_woke{0};
    void write(const LiveView& v) noexcept;
    [[nodiscard]] LiveView read() const noexcept;
  };
  void watch(int cpu) noexcept;

  StallWatchOptions options_;
  std::uint64_t threshold_ns_ = 0;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> conclusive_{true};
  std::atomic<int> ready_{0};
  mutable std::mutex mu_;
  std::vector<std::vector<Stall>> per_cpu_;
  std::vector<std::uint64_t> dropped_;
  std::unique_ptr<Live[]> live_;
  int cpus_ = 0;
};

}  // namespace digitus::node
