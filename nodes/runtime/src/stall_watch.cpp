#include "digitus/node/stall_watch.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::node {
namespace {

void check_sample_time(double ts) {
  if (!std::isfinite(ts) || ts <= 0)
    throw ConfigError("stall watch: sample time " + std::to_string(ts) +
                      " s: wanted a finite time > 0");
}

}  // namespace

StallWatchOptions StallWatchOptions::for_sample_time(double ts) {
  check_sample_time(ts);
  StallWatchOptions o;
  o.period_s = std::min(0.001, ts / 2);
  o.threshold_s = std::min(0.002, ts / 2);
  return o;
}

StallWatchOptions StallWatchOptions::for_deadlines(double ts) {
  check_sample_time(ts);
  StallWatchOptions o;
  o.period_s = o.threshold_s = std::min(0.001, ts / 4);
  o.capacity = 0;
  return o;
}

void StallWatch::Live::write(const LiveView& v) noexcept {
  const std::uint32_t s = seq.load(std::memory_order_relaxed);
  seq.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  next_due.store(v.next_due, std::memory_order_relaxed);
  last_due.store(v.last_due, std::memory_order_relaxed);
  last_woke.store(v.last_woke, std::memory_order_relaxed);
  seq.store(s + 2, std::memory_order_release);
}

StallWatch::LiveView StallWatch::Live::read() const noexcept {
  LiveView v;
  for (;;) {
    const std::uint32_t s1 = seq.load(std::memory_order_acquire);
    v.next_due = next_due.load(std::memory_order_relaxed);
    v.last_due = last_due.load(std::memory_order_relaxed);
    v.last_woke = last_woke.load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if ((s1 & 1U) == 0 && seq.load(std::memory_order_relaxed) == s1) return v;
  }
}

StallWatch::StallWatch(StallWatchOptions options)
    : options_(options),
      threshold_ns_(static_cast<std::uint64_t>(std::llround(options.threshold_s * 1e9))) {
  cpus_ = std::max(1, static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN)));
  per_cpu_.resize(static_cast<std::size_t>(cpus_));
  for (auto& v : per_cpu_) v.reserve(options_.capacity);
  dropped_.assign(static_cast<std::size_t>(cpus_), 0);
  live_ = std::make_unique<Live[]>(static_cast<std::size_t>(cpus_));
}

StallWatch::~StallWatch() { stop(); }

void StallWatch::start() {
  if (!threads_.empty()) return;
  stop_.store(false);
  ready_.store(0);
  for (int cpu = 0; cpu < cpus_; ++cpu) threads_.emplace_back([this, cpu] { watch(cpu); });
  while (ready_.load() < cpus_) std::this_thread::sleep_for(std::chrono::microseconds(100));
}

void StallWatch::stop() {
  stop_.store(true);
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void StallWatch::watch(int cpu) noexcept {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const bool pinned = ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set) == 0;
  sched_param sp{};
  sp.sched_priority = 99;
  const bool fifo = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) == 0;
  if (!pinned || !fifo) conclusive_.store(false);
  const auto period = static_cast<std::uint64_t>(options_.period_s * 1e9);
  Live& live = live_[static_cast<std::size_t>(cpu)];
  LiveView view;
  std::uint64_t due = now_ns();
  view.next_due = due + period;
  live.write(view);
  ready_.fetch_add(1);
  while (!stop_.load(std::memory_order_relaxed)) {
    due += period;
    const timespec ts{static_cast<time_t>(due / 1'000'000'000ULL),
                      static_cast<long>(due % 1'000'000'000ULL)};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
    const std::uint64_t woke = now_ns();
    if (woke > due + threshold_ns_) {
      view.last_due = due;
      view.last_woke = woke;
    }
    if (woke > due + threshold_ns_ && options_.capacity > 0) {
      std::lock_guard<std::mutex> lk(mu_);
      auto& v = per_cpu_[static_cast<std::size_t>(cpu)];
      if (v.size() < v.capacity())
        v.push_back({cpu, due, woke});
      else
        ++dropped_[static_cast<std::size_t>(cpu)];
    }
    if (woke > due + period) due = woke;  // resume from now: one stall, not a burst of them
    view.next_due = due + period;
    live.write(view);
  }
}

std::vector<Stall> StallWatch::stalls() const {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<Stall> all;
  for (const auto& v : per_cpu_) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end(),
            [](const Stall& a, const Stall& b) { return a.due_ns < b.due_ns; });
  return all;
}

std::uint64_t StallWatch::dropped() const {
  std::lock_guard<std::mutex> lk(mu_);
  std::uint64_t n = 0;
  for (auto d : dropped_) n += d;
  return n;
}

}  // namespace digitus::node
