#pragma once
// The one loop of every Digitus node (docs/architecture.md "Executor"). A node declares its
// inputs (readers made with input()), its outputs (its own writers), when it is ready, and its
// step; the executor owns everything else about the loop:
//   - it sleeps in the kernel until an input makes the node ready, a node deadline
//     (next_wake) or a timer tick (period_s > 0: absolute deadlines k * period) comes;
//   - it runs the step under one lock, so a step never runs twice at once, and measures its
//     time (StepStats) and the timer's lateness;
//   - it publishes NodeStatus at its cadence (name, stamp, seq, step times, deadline misses;
//     the node fills mode and text).
// Dispatch: kThread (default) steps on the executor's own thread, woken by the vendor's
// thread that delivered the input (a thread hand-off per hop); kListener steps right in the
// vendor's thread when that input makes the node ready (no hand-off: one wake-up per hop);
// timers and deadlines still run on the executor's thread. docs/architecture.md says which is
// the default and why (measured).
// The executor owns the node's flight recorder (flight_recorder.hpp): the step marks the hops
// it sees under the step lock and calls end_tick(k); run() flushes it at the end.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>

#include "digitus/bus/participant.hpp"
#include "digitus/node/flight_recorder.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::node {

/// Why the step runs.
enum class Wake : std::uint8_t {
  kInput,    ///< an input made the node ready
  kTimer,    ///< the periodic timer's tick (period_s > 0)
  kDeadline  ///< next_wake() or the longest sleep passed (timeouts, status)
};

/// What a timer does after a tick later than a whole period (docs/realtime.md "Late ticks").
enum class TimerOverrun {
  kCatchUp,  ///< keep the absolute deadlines: the missed ticks run back to back
  kResync,   ///< resume from now: the next tick at once, then a period apart (a stream at a
             ///< sample rate, the EMG source's)
  kSkip,     ///< keep the grid and skip the missed ticks: the step is told how many
             ///< (StepContext::skipped_ticks; the wall-clock plant)
};

struct ExecutorOptions {
  std::string name;              ///< NodeStatus key (at most 31 characters)
  double status_period_s = 0.5;  ///< NodeStatus cadence
  double period_s = 0.0;         ///< > 0: a timer tick every period_s (absolute deadlines)
  double max_sleep_s = 0.05;     ///< the step runs at least this often (timeouts)
  TimerOverrun overrun = TimerOverrun::kCatchUp;  ///< after a tick later than a period
  Dispatch dispatch = Dispatch::kThread;
};

/// What the executor tells the step.
struct StepContext {
  std::uint64_t now_ns = 0;
  Wake wake = Wake::kDeadline;
  /// kTimer: how late the wake-up was against the tick's deadline (ns, >= 0).
  std::int64_t timer_lateness_ns = 0;
  std::uint64_t timer_tick = 0;  ///< kTimer: 0, 1, 2, ... since run() started
  /// kTimer with TimerOverrun::kSkip: the ticks whose deadlines passed too while this one was
  /// late (they do not run; timer_tick counts them); 0 otherwise.
  std::uint64_t skipped_ticks = 0;
};

class Executor {
 public:
  /// The NodeStatus writer is created on p.
  Executor(bus::Participant& p, ExecutorOptions options);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// The node's declarations (set before run() or the first input).
  /// ready(): true when a step has work, and true until the step has done it (the executor
  /// asks more than once: after every input, and again to tell why it steps). Runs on the
  /// executor's thread or, in listener dispatch, the vendor's thread, always under the step
  /// lock, so it may take samples from the node's hand-off buffers (keeping them pending).
  void set_ready(std::function<bool()> ready) { ready_ = std::move(ready); }
  /// step(ctx): returns true when it did work (then its time goes into the statistics).
  void set_step(std::function<bool(const StepContext&)> step) { step_ = std::move(step); }
  /// next_wake(): the node's own next deadline in now_ns() time (0 = none).
  void set_next_wake(std::function<std::uint64_t()> f) { next_wake_ = std::move(f); }
  /// status(s): fills mode and text of the NodeStatus about to be published.
  void set_status(std::function<void(bus::NodeStatus&)> f) { status_ = std::move(f); }
  /// The node's deadline-miss counter, reported in NodeStatus (default: the timer's
  /// overruns, ticks later than half a period).
  void set_deadline_misses(const std::uint64_t* counter) { misses_ = counter; }

  /// Reader options for one of the node's inputs: the executor is woken by every sample, and
  /// in listener dispatch steps on the delivering thread when the node is ready. The node's
  /// own on_sample (stores the sample) runs first.
  template <class T>
  [[nodiscard]] bus::ReaderOptions<T> input(bus::ReaderOptions<T> o) {
    if (options_.dispatch == Dispatch::kThread) {
      o.trigger = &trigger_;
      return o;
    }
    // Listener: the vendor's thread steps itself and wakes the executor's thread only when
    // it could not (the step was busy, or the node is not ready yet and may have a new
    // deadline), so a stepped input costs no second wake-up.
    o.trigger = nullptr;
    auto inner = std::move(o.on_sample);
    o.on_sample = [this, inner = std::move(inner)](const T& m, const bus::SampleInfo& i) {
      if (inner) inner(m, i);
      on_listener_input();
    };
    return o;
  }

  /// Loops until stop (or request_stop()): waits, steps, publishes NodeStatus, and once more
  /// at the end (then stopping() is true). Returns 0.
  int run(const StopFlag& stop);
  /// Ends run() after the current step (a node that has finished, e.g. after --ticks).
  void request_stop() noexcept { stop_requested_.store(true, std::memory_order_release); }
  /// True while run() publishes its last NodeStatus.
  [[nodiscard]] bool stopping() const noexcept { return stopping_; }
  /// One wait-and-step pass with `deadline` as the longest wait (tests; run() uses it).
  /// Returns true when a step ran and did work.
  bool spin_once(std::uint64_t deadline_ns);
  /// Publishes NodeStatus now (run() does it at its cadence and once at the end).
  void publish_status() noexcept;
  /// The NodeStatus publish_status() would send.
  [[nodiscard]] bus::NodeStatus make_status();

  /// The node's flight recorder (use it from the step: the step lock serialises it).
  [[nodiscard]] FlightRecorder& recorder() { return recorder_; }
  /// End of the node's work for tick k: samples rusage into the recorder (one getrusage) and
  /// queues a dump that is due on the node's log (log_sink()). From the step; a repeat for the
  /// same tick does nothing, so the rusage sample is taken once per tick.
  void end_tick(std::uint64_t tick) noexcept {
    if (ended_any_ && tick == ended_tick_) return;
    ended_any_ = true;
    ended_tick_ = tick;
    recorder_.sample_rusage(tick);
    recorder_.poll(tick, &log_sink());
  }

  [[nodiscard]] StepStats& step_stats() { return step_stats_; }
  /// Timer lateness (us) of the periodic tick.
  [[nodiscard]] StepStats& lateness() { return lateness_; }
  /// Timer ticks that woke later than half a period.
  [[nodiscard]] std::uint64_t overruns() const { return overruns_; }
  [[nodiscard]] const ExecutorOptions& options() const { return options_; }
  /// Serialises with the step (a node's own off-loop work that touches step state).
  [[nodiscard]] std::unique_lock<std::mutex> lock() { return std::unique_lock(step_mutex_); }

 private:
  void on_listener_input() noexcept;
  bool run_step(const StepContext& ctx) noexcept;

  ExecutorOptions options_;
  bus::Writer<bus::NodeStatus> status_writer_;
  bus::Trigger trigger_;
  std::mutex step_mutex_;
  std::function<bool()> ready_;
  std::function<bool(const StepContext&)> step_;
  std::function<std::uint64_t()> next_wake_;
  std::function<void(bus::NodeStatus&)> status_;
  const std::uint64_t* misses_ = nullptr;
  FlightRecorder recorder_;
  StepStats step_stats_;
  StepStats lateness_;
  std::uint64_t status_seq_ = 0;
  std::uint64_t next_status_ns_ = 0;
  std::uint64_t next_timer_ns_ = 0;  // 0 = not started
  std::uint64_t timer_tick_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t write_errors_ = 0;
  std::uint64_t ended_tick_ = 0;  // end_tick's last tick
  bool ended_any_ = false;
  std::atomic<bool> stop_requested_{false};
  bool stopping_ = false;
};

}  // namespace digitus::node
