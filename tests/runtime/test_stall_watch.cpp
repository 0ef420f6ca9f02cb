// node::StallWatch's live view (the gateway's CPU watch): a CPU taken by a SCHED_FIFO 99 task
// (what a stopped vCPU looks like from inside: nothing below it runs there) is reported while
// it lasts and after, and a SCHED_OTHER task spinning on that CPU (a node hung in user space)
// is not. Real threads on real CPUs: needs SCHED_FIFO 99 (root) and two CPUs, else skipped
// with the reason.
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "digitus/node/runtime.hpp"
#include "digitus/node/stall_watch.hpp"

using digitus::node::now_ns;
using digitus::node::Stall;
using digitus::node::StallWatch;
using digitus::node::StallWatchOptions;

namespace {

constexpr std::uint64_t kMs = 1'000'000;

bool pin_self(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set) == 0;
}

/// Spins on `cpu` for `ms` at SCHED_FIFO 99 (fifo) or SCHED_OTHER; returns [start, end].
/// (Catch's assertions are for the test's own thread: the helper threads report back.)
std::pair<std::uint64_t, std::uint64_t> spin_on(int cpu, bool fifo, std::uint64_t ms) {
  std::pair<std::uint64_t, std::uint64_t> span;
  bool set = true;
  std::thread t([&] {
    set = pin_self(cpu);
    if (fifo) {
      sched_param sp{};
      sp.sched_priority = 99;
      set = set && ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) == 0;
    }
    span.first = now_ns();
    while (now_ns() < span.first + ms * kMs) {
    }
    span.second = now_ns();
  });
  t.join();
  REQUIRE(set);
  return span;
}

struct Seen {
  std::uint64_t longest = 0;      ///< the longest interval reported
  std::uint64_t in_progress = 0;  ///< ... of those reported as going on (to = the poll's now)
};

/// What not_running reports for `cpu`, polled every 0.5 ms from another CPU while `work`
/// runs, of the intervals that end after `work` began (the CPU's last completed stall is
/// reported until the next one).
template <class Work>
Seen seen_while(const StallWatch& w, int cpu, Work&& work) {
  std::atomic<bool> done{false};
  Seen seen;
  const std::uint64_t begin = now_ns();
  bool pinned = true;
  std::thread poller([&] {
    pinned = pin_self(cpu == 0 ? 1 : 0);
    while (!done.load()) {
      const std::uint64_t now = now_ns();
      w.not_running(now, [&](int c, std::uint64_t from, std::uint64_t to) {
        if (c != cpu || to <= begin || to <= from) return;
        seen.longest = std::max(seen.longest, to - from);
        if (to == now) seen.in_progress = std::max(seen.in_progress, to - from);
      });
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  work();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the completed stall too
  done.store(true);
  poller.join();
  REQUIRE(pinned);
  return seen;
}

}  // namespace

TEST_CASE("stall watch: a CPU taken by a SCHED_FIFO 99 task is reported, while it lasts and "
          "after; a SCHED_OTHER spin on it is not") {
  if (::sysconf(_SC_NPROCESSORS_ONLN) < 2) {
    WARN("SKIPPED: one CPU: the watch of a taken CPU cannot be read from another");
    return;
  }
  StallWatchOptions o = StallWatchOptions::for_deadlines(0.001);  // 0.25 ms, 0.25 ms
  o.capacity = 64;
  StallWatch w(o);
  w.start();
  if (!w.conclusive()) {
    WARN("SKIPPED: SCHED_FIFO 99 not permitted here (root or RLIMIT_RTPRIO 99 needed)");
    return;
  }
  // The poller sees CPU 0's interval grow while the spin lasts, and then the whole of it:
  // 20 ms less what the watch cannot know (up to a period and the threshold, 0.5 ms; in
  // progress also up to a poll, 0.5 ms, and the poller's own wake-up).
  std::pair<std::uint64_t, std::uint64_t> span;
  const Seen fifo = seen_while(w, 0, [&] { span = spin_on(0, true, 20); });
  CHECK(fifo.in_progress >= 17 * kMs);
  CHECK(fifo.longest >= 19 * kMs);
  CHECK(fifo.longest <= 21 * kMs);
  // Kept: one stall of CPU 0 from the spin's start to its end.
  const std::vector<Stall> all = w.stalls();
  const bool kept = std::any_of(all.begin(), all.end(), [&](const Stall& s) {
    return s.cpu == 0 && s.due_ns >= span.first && s.due_ns <= span.first + kMs &&
           s.woke_ns >= span.second;
  });
  CHECK(kept);
  // A SCHED_OTHER spin of the same length: the watch thread preempts it, nothing near 20 ms.
  // (The host may stop a vCPU for a few ms in any window: three tries, one clean is enough.)
  std::uint64_t other = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    other = seen_while(w, 0, [&] { (void)spin_on(0, false, 20); }).longest;
    if (other < 10 * kMs) break;
  }
  CHECK(other < 10 * kMs);
  w.stop();
}
