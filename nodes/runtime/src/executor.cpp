#include "digitus/node/executor.hpp"

#include <algorithm>

#include "digitus/common/error.hpp"

namespace digitus::node {
namespace {

using Clock = bus::Trigger::Clock;

Clock::time_point to_time_point(std::uint64_t ns) {
  return Clock::time_point(
      std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(ns)));
}
std::uint64_t to_ns(double s) { return static_cast<std::uint64_t>(s * 1e9 + 0.5); }

}  // namespace

Executor::Executor(bus::Participant& p, ExecutorOptions options)
    : options_(std::move(options)), status_writer_(p), recorder_(options_.name), lateness_(4096) {
  if (options_.name.size() > 31)
    throw ConfigError("node name '" + options_.name + "' is longer than 31 characters");
  if (!(options_.status_period_s > 0 && options_.status_period_s <= 60))
    throw ConfigError("status period " + std::to_string(options_.status_period_s) +
                      " s out of range (allowed: (0, 60] s)");
  if (!(options_.period_s >= 0 && options_.period_s <= 60))
    throw ConfigError("timer period " + std::to_string(options_.period_s) +
                      " s out of range (allowed: 0 (none) or up to 60 s)");
  if (!(options_.max_sleep_s > 0 && options_.max_sleep_s <= 10))
    throw ConfigError("max_sleep " + std::to_string(options_.max_sleep_s) +
                      " s out of range (allowed: (0, 10] s)");
}

Executor::~Executor() = default;

void Executor::on_listener_input() noexcept {
  std::unique_lock<std::mutex> lk(step_mutex_, std::try_to_lock);
  if (lk.owns_lock() && ready_ && ready_()) {
    StepContext ctx;
    ctx.now_ns = now_ns();
    ctx.wake = Wake::kInput;
    (void)run_step(ctx);
    return;
  }
  if (lk.owns_lock()) lk.unlock();
  trigger_.notify();  // the executor's thread takes it from here
}

bool Executor::run_step(const StepContext& ctx) noexcept {
  if (!step_) return false;
  const bool worked = step_(ctx);
  if (worked) step_stats_.add(static_cast<double>(now_ns() - ctx.now_ns) * 1e-3);
  return worked;
}

bool Executor::spin_once(std::uint64_t deadline_ns) {
  const bool periodic = options_.period_s > 0;
  if (periodic && next_timer_ns_ == 0) next_timer_ns_ = now_ns();  // tick 0 at once
  if (periodic) deadline_ns = std::min(deadline_ns, next_timer_ns_);
  // Sleep until ready, the deadline, or the node's own next deadline; an input can bring that
  // one closer (a state that starts a window wait), so the wait ends to recompute it.
  for (;;) {
    std::uint64_t until = deadline_ns;
    if (next_wake_) {
      std::lock_guard<std::mutex> g(step_mutex_);
      const std::uint64_t w = next_wake_();
      if (w != 0) until = std::min(until, w);
    }
    if (now_ns() >= until) break;
    bool moved = false;
    (void)trigger_.wait_until(to_time_point(until), [&] {
      std::lock_guard<std::mutex> g(step_mutex_);
      if (ready_ && ready_()) return true;
      if (next_wake_) {
        const std::uint64_t w = next_wake_();
        moved = w != 0 && w < until;
      }
      return moved;
    });
    if (!moved) break;
  }
  std::lock_guard<std::mutex> g(step_mutex_);
  StepContext ctx;
  ctx.now_ns = now_ns();
  if (periodic && ctx.now_ns >= next_timer_ns_) {
    ctx.wake = Wake::kTimer;
    ctx.timer_lateness_ns = static_cast<std::int64_t>(ctx.now_ns - next_timer_ns_);
    ctx.timer_tick = timer_tick_++;
    lateness_.add(static_cast<double>(ctx.timer_lateness_ns) * 1e-3);
    const std::uint64_t period = to_ns(options_.period_s);
    if (static_cast<std::uint64_t>(ctx.timer_lateness_ns) > period / 2) ++overruns_;
    next_timer_ns_ += period;  // absolute deadlines: a late tick does not shift the next
    if (options_.overrun == TimerOverrun::kResync && next_timer_ns_ < ctx.now_ns) {
      next_timer_ns_ = ctx.now_ns;
    } else if (options_.overrun == TimerOverrun::kSkip && next_timer_ns_ <= ctx.now_ns) {
      // The deadlines that passed while this tick was late: skipped, on the same grid.
      const std::uint64_t n = (ctx.now_ns - next_timer_ns_) / period + 1;
      ctx.skipped_ticks = n;
      timer_tick_ += n;
      next_timer_ns_ += n * period;
    }
  } else if (ready_ && ready_()) {
    ctx.wake = Wake::kInput;
  } else {
    ctx.wake = Wake::kDeadline;
  }
  return run_step(ctx);
}

bus::NodeStatus Executor::make_status() {
  std::lock_guard<std::mutex> g(step_mutex_);
  bus::NodeStatus st = node_status(options_.name, now_ns(), ++status_seq_, step_stats_,
                                   misses_ != nullptr ? *misses_ : overruns_);
  if (status_) status_(st);
  return st;
}

void Executor::publish_status() noexcept {
  const bus::NodeStatus st = make_status();
  if (status_writer_.write(st) != bus::WriteStatus::kOk) ++write_errors_;
}

int Executor::run(const StopFlag& stop) {
  const std::uint64_t status_period = to_ns(options_.status_period_s);
  const std::uint64_t max_sleep = to_ns(options_.max_sleep_s);
  next_status_ns_ = now_ns();
  while (!stop.load(std::memory_order_acquire) &&
         !stop_requested_.load(std::memory_order_acquire)) {
    (void)spin_once(std::min(now_ns() + max_sleep, next_status_ns_));
    const std::uint64_t after = now_ns();
    if (after >= next_status_ns_) {
      publish_status();
      next_status_ns_ += status_period;
      if (next_status_ns_ < after) next_status_ns_ = after + status_period;
    }
  }
  stopping_ = true;
  {
    std::lock_guard<std::mutex> g(step_mutex_);
    recorder_.flush(&log_sink());
  }
  publish_status();
  return 0;
}

}  // namespace digitus::node
