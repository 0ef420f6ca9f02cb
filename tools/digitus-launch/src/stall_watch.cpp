#include "digitus/launch/stall_watch.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/node/realtime.hpp"

namespace digitus::launch {
namespace {

std::uint64_t mono_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(t.tv_nsec);
}

}  // namespace

StallWatchOptions StallWatchOptions::for_sample_time(double ts) {
  if (!std::isfinite(ts) || ts <= 0)
    throw ConfigError("stall watch: sample time " + std::to_string(ts) +
                      " s: wanted a finite time > 0");
  StallWatchOptions o;
  o.period_s = std::min(0.001, ts / 2);
  o.threshold_s = std::min(0.002, ts / 2);
  return o;
}

StallWatch::StallWatch(StallWatchOptions options) : options_(options) {
  cpus_ = std::max(1, static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN)));
  per_cpu_.resize(static_cast<std::size_t>(cpus_));
  for (auto& v : per_cpu_) v.reserve(options_.capacity);
  dropped_.assign(static_cast<std::size_t>(cpus_), 0);
}

StallWatch::~StallWatch() { stop(); }

void StallWatch::start() {
  if (!threads_.empty()) return;
  stop_.store(false);
  for (int cpu = 0; cpu < cpus_; ++cpu) threads_.emplace_back([this, cpu] { watch(cpu); });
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
  const auto threshold = static_cast<std::uint64_t>(options_.threshold_s * 1e9);
  std::uint64_t due = mono_ns();
  while (!stop_.load(std::memory_order_relaxed)) {
    due += period;
    const timespec ts{static_cast<time_t>(due / 1'000'000'000ULL),
                      static_cast<long>(due % 1'000'000'000ULL)};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
    const std::uint64_t woke = mono_ns();
    if (woke > due + threshold) {
      std::lock_guard<std::mutex> lk(mu_);
      auto& v = per_cpu_[static_cast<std::size_t>(cpu)];
      if (v.size() < v.capacity())
        v.push_back({cpu, due, woke});
      else
        ++dropped_[static_cast<std::size_t>(cpu)];
    }
    if (woke > due + period) due = woke;  // resume from now: one stall, not a burst of them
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

nlohmann::json StallWatch::report(std::uint64_t run_start_ns) const {
  const std::vector<Stall> all = stalls();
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
  std::uint64_t dropped = 0;
  {
    std::lock_guard<std::mutex> lk(mu_);
    for (auto d : dropped_) dropped += d;
  }
  const bool c = conclusive();
  const node::KernelPreemption kp = node::kernel_preemption();
  return {{"watch", c ? "SCHED_FIFO 99, one pinned thread per CPU (" + std::to_string(cpus_) +
                            " CPUs), 1 ms wake-ups"
                      : "SCHED_FIFO 99 not permitted: the launcher's own scheduling (a hint "
                        "only)"},
          {"conclusive", c},
          // What a stall can also be on this machine: kernel work a woken real-time thread
          // must wait for when the kernel does not preempt (docs/realtime.md).
          {"kernel_preemption", kp.model},
          {"kernel_preemption_source", kp.source},
          {"threshold_ms", options_.threshold_s * 1e3},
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
