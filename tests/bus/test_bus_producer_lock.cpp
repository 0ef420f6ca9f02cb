// ProducerLock under SCHED_FIFO (issue 11): a producer of higher priority that finds the lock
// held by a producer of lower priority on the same CPU must let the holder run. With plain
// spinning the waiter keeps the CPU and the holder never releases: a livelock. The test pins
// both threads to one CPU, at SCHED_FIFO 10 (holder) and 20 (waiter). Needs the right to use
// SCHED_FIFO (root or RLIMIT_RTPRIO >= 20); without it the test says so and checks nothing.
#include <catch2/catch.hpp>

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <utility>

#include "digitus/bus/handoff.hpp"

namespace {
using Clock = std::chrono::steady_clock;

// The first two CPUs this thread may run on (-1 where there is none).
std::pair<int, int> two_allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::pair<int, int> out{-1, -1};
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    if (out.first < 0) {
      out.first = c;
    } else {
      out.second = c;
      break;
    }
  }
  return out;
}

// Pins the calling thread to one CPU for its lifetime in scope, then restores its mask.
class PinnedHere {
 public:
  explicit PinnedHere(int cpu) {
    pthread_getaffinity_np(pthread_self(), sizeof old_, &old_);
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
  ~PinnedHere() { pthread_setaffinity_np(pthread_self(), sizeof old_, &old_); }
  PinnedHere(const PinnedHere&) = delete;
  PinnedHere& operator=(const PinnedHere&) = delete;

 private:
  cpu_set_t old_{};
};

// Puts the calling thread at SCHED_FIFO prio, then pins it to cpu (in this order: a
// SCHED_OTHER thread moved onto a CPU that a FIFO thread keeps busy would wait there until
// the kernel's real-time throttling); false if not permitted.
bool go_fifo(int cpu, int prio) {
  sched_param p{};
  p.sched_priority = prio;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

bool fifo_permitted() {
  bool ok = false;
  std::thread t([&] {
    sched_param p{};
    p.sched_priority = 20;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  });
  t.join();
  return ok;
}
}  // namespace

TEST_CASE("ProducerLock: a SCHED_FIFO waiter lets a lower-priority holder on its CPU finish",
          "[bus][realtime]") {
  if (!fifo_permitted()) {
    WARN("SCHED_FIFO not permitted (not root, RLIMIT_RTPRIO < 20): nothing checked");
    return;
  }
  const auto [cpu, watcher_cpu] = two_allowed_cpus();
  if (watcher_cpu < 0) {
    WARN("one CPU only: the watching thread could not run beside the two: nothing checked");
    return;
  }
  // This thread watches from the other CPU, so the FIFO threads never starve it.
  const PinnedHere pinned(watcher_cpu);
  digitus::bus::ProducerLock lock;
  std::atomic<bool> held{false}, waiter_ready{false}, holder_done{false}, waiter_done{false},
      setup_failed{false};
  std::thread holder([&] {
    if (!go_fifo(cpu, 10)) {
      setup_failed = true;
      return;
    }
    lock.lock();
    held = true;
    while (!waiter_ready.load() && !setup_failed.load()) {
    }
    // 20 ms of work with the lock held; the waiter, now FIFO 20 on this CPU, preempts this
    // thread as soon as it spins.
    const auto until = Clock::now() + std::chrono::milliseconds(20);
    while (Clock::now() < until) {
    }
    lock.unlock();
    holder_done = true;
  });
  while (!held.load() && !setup_failed.load()) std::this_thread::yield();
  REQUIRE_FALSE(setup_failed.load());
  std::thread waiter([&] {
    if (!go_fifo(cpu, 20)) {
      setup_failed = true;
      return;
    }
    waiter_ready = true;
    lock.lock();  // held by the lower-priority thread on this CPU
    lock.unlock();
    waiter_done = true;
  });
  // The main thread is SCHED_OTHER and not pinned: it watches. 20 ms are needed; 5 s means a
  // livelock, which it then breaks (the waiter back to SCHED_OTHER) so the test can end.
  const auto t0 = Clock::now();
  while (!waiter_done.load() && !setup_failed.load() && Clock::now() - t0 < std::chrono::seconds(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const bool finished = waiter_done.load();
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!finished && !setup_failed.load()) {
    sched_param p{};
    (void)pthread_setschedparam(waiter.native_handle(), SCHED_OTHER, &p);
  }
  waiter.join();
  holder.join();
  REQUIRE_FALSE(setup_failed.load());
  INFO("waiter got the lock after " << ms << " ms (the holder needs 20 ms)");
  CHECK(finished);
  CHECK(holder_done.load());
}
