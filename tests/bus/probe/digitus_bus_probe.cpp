// digitus-bus-probe: the multi-process test helper. Acts as a writer, or as one of several
// checking readers, for any topic on any vendor; the CTest scripts in tests/bus drive it.
//   writer    write deterministic samples (samples.hpp) of the selected topics until killed
//   check     receive every (topic, key) and compare it field by field with what must be sent
//   fault     measure deadline-missed and liveliness-lost after the writer is killed -9
//   owner     exclusive ownership: the weak writer takes over when the strong one dies
//   incompat  expect a requested-incompatible-QoS event naming a policy
//   bad-write expect kTooLong for a sequence over its bound
//   alloc     print operator-new calls per write+receive (figures only)
//   batch-writer / batch-reader  Writer::Send::kBatch: six keyed samples held until flush()
#include <algorithm>
#include <cstdlib>
#include <new>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "digitus/bus/cli.hpp"
#include "digitus/bus/json.hpp"
#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "samples.hpp"

namespace bus = digitus::bus;
using Clock = std::chrono::steady_clock;

// The replaced operator new/delete below pair malloc with free on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
// Counts heap allocations of this process (role "alloc" reports them per write).
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double now_ms() {
  return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
}
std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

struct Args {
  std::string role = "check";
  std::string topic = "all";
  std::string topic_name;  // DDS name override (single topic only)
  double period_ms = 20;
  double timeout_s = 20;
  double deadline_ms = -1, lease_ms = -1, slack_ms = 150;
  bool reliable = false, best_effort = false, exclusive = false;
  int strength = -1, only_key = -1, strong = 20, weak = 10;
  std::string expect_policy = "RELIABILITY";
  std::string expect_held = "yes";  // batch-reader: "yes" (held until flush) or "no"
};

std::vector<bus::TypeId> selected(const Args& a) {
  std::vector<bus::TypeId> out;
  if (a.topic == "all") {
    for (const auto& row : bus::topic_table()) out.push_back(row.type);
    return out;
  }
  auto t = bus::find_topic(a.topic);
  if (!t) throw digitus::ConfigError("unknown topic '" + a.topic + "'");
  out.push_back(*t);
  return out;
}

bus::Qos qos_for(bus::TypeId t, const Args& a) {
  bus::Qos q = bus::topic_info(t).qos;
  if (a.reliable) q.reliability = bus::Reliability::kReliable;
  if (a.best_effort) q.reliability = bus::Reliability::kBestEffort;
  if (a.deadline_ms >= 0) q.deadline_ns = static_cast<std::int64_t>(a.deadline_ms * 1e6);
  if (a.lease_ms >= 0) q.lease_ns = static_cast<std::int64_t>(a.lease_ms * 1e6);
  if (a.exclusive) q.ownership = bus::Ownership::kExclusive;
  if (a.strength >= 0) q.ownership_strength = a.strength;
  return q;
}

std::string name_for(bus::TypeId t, const Args& a) {
  return a.topic_name.empty() ? std::string(bus::topic_info(t).name) : a.topic_name;
}

int run_writer(bus::Participant& p, const Args& a) {
  std::vector<std::function<void(std::uint64_t)>> writers;
  for (bus::TypeId t : selected(a)) {
    writers.push_back(bus::visit_type(t, [&](auto tag) -> std::function<void(std::uint64_t)> {
      using T = decltype(tag);
      bus::WriterOptions o;
      o.qos = qos_for(t, a);
      o.topic = name_for(t, a);
      auto w = std::make_shared<bus::Writer<T>>(p, o);
      const int keys = digitus::bus::testing::key_count(t);
      const int only = a.only_key, strength = a.strength;
      return [w, keys, only, strength](std::uint64_t seq) {
        for (int k = 0; k < keys; ++k) {
          if (only >= 0 && k != only) continue;
          T m = digitus::bus::testing::make_sample<T>(k, seq);
          if constexpr (std::is_same_v<T, bus::MotorCommand>) {
            if (strength >= 0) m.controller_id = static_cast<std::uint32_t>(strength);
          }
          m.stamp_ns = wall_ns();
          const bus::WriteStatus s = w->write(m);
          if (s != bus::WriteStatus::kOk)
            std::fprintf(stderr, "write failed: %s\n", bus::to_string(s));
        }
      };
    }));
  }
  std::printf("WRITING %zu topics\n", writers.size());
  std::fflush(stdout);
  const auto end = Clock::now() + std::chrono::duration<double>(a.timeout_s);
  for (std::uint64_t seq = 1; !g_stop && Clock::now() < end; ++seq) {
    for (auto& w : writers) w(seq);
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(a.period_ms));
  }
  return 0;
}

// ---- check: every (topic, key) received and equal to the rebuilt sample ------------------------
int run_check(bus::Participant& p, const Args& a) {
  struct Slot {
    std::string topic;
    int keys = 1;
    std::vector<int> ok;
    std::atomic<int> mismatches{0};
    std::string first_mismatch;
  };
  std::mutex mutex;
  std::vector<std::unique_ptr<Slot>> slots;
  std::vector<std::shared_ptr<void>> readers;
  bus::Trigger trigger;
  for (bus::TypeId t : selected(a)) {
    auto slot = std::make_unique<Slot>();
    slot->topic = name_for(t, a);
    slot->keys = digitus::bus::testing::key_count(t);
    slot->ok.assign(static_cast<std::size_t>(slot->keys), 0);
    Slot* s = slot.get();
    slots.push_back(std::move(slot));
    readers.push_back(bus::visit_type(t, [&](auto tag) -> std::shared_ptr<void> {
      using T = decltype(tag);
      bus::ReaderOptions<T> o;
      o.qos = qos_for(t, a);
      o.topic = s->topic;
      o.trigger = &trigger;
      o.on_sample = [s, &mutex](const T& got) {
        const int k = digitus::bus::testing::key_of(got);
        T want = digitus::bus::testing::make_sample<T>(k, got.seq);
        want.stamp_ns = got.stamp_ns;
        const auto jg = bus::to_json(got), jw = bus::to_json(want);
        std::lock_guard<std::mutex> lock(mutex);
        if (k < 0 || k >= s->keys || jg != jw || got.stamp_ns == 0) {
          if (s->mismatches++ == 0) s->first_mismatch = "got " + jg.dump() + " want " + jw.dump();
          return;
        }
        s->ok[static_cast<std::size_t>(k)]++;
      };
      return std::make_shared<bus::Reader<T>>(p, o);
    }));
  }
  auto done = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto& s : slots) {
      if (s->mismatches > 0) return true;
      for (int n : s->ok)
        if (n == 0) return false;
    }
    return true;
  };
  (void)trigger.wait_for(
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a.timeout_s)),
      [&] { return g_stop || done(); });
  readers.clear();
  int failures = 0;
  for (auto& s : slots) {
    int missing = 0;
    for (int n : s->ok) missing += n == 0;
    const bool good = missing == 0 && s->mismatches == 0;
    failures += !good;
    std::printf("%-18s keys %d  missing %d  mismatches %d  %s\n", s->topic.c_str(), s->keys,
                missing, s->mismatches.load(), good ? "OK" : "FAIL");
    if (s->mismatches > 0) std::printf("  first mismatch: %s\n", s->first_mismatch.c_str());
  }
  std::printf(failures == 0 ? "CHECK PASSED\n" : "CHECK FAILED\n");
  return failures == 0 ? 0 : 1;
}

// ---- fault: deadline missed and liveliness lost after kill -9 -----------------------------------
int run_fault(bus::Participant& p, const Args& a) {
  std::mutex mutex;
  double last_sample = 0;
  std::vector<double> deadline_events, lost_events;
  std::int32_t alive = 0;
  bus::ReaderOptions<bus::MotorCommand> o;
  o.qos = qos_for(bus::TypeId::kMotorCommand, a);
  o.topic = name_for(bus::TypeId::kMotorCommand, a);
  o.on_sample = [&](const bus::MotorCommand&) {
    std::lock_guard<std::mutex> lock(mutex);
    last_sample = now_ms();
  };
  o.on_status = [&](const bus::StatusEvent& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (e.kind == bus::StatusKind::kRequestedDeadlineMissed) deadline_events.push_back(now_ms());
    if (e.kind == bus::StatusKind::kLivelinessChanged) {
      if (e.current < alive) lost_events.push_back(now_ms());
      alive = e.current;
    }
  };
  bus::Reader<bus::MotorCommand> reader(p, o);
  const double t0 = now_ms();
  bool ready = false;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::lock_guard<std::mutex> lock(mutex);
    const double t = now_ms();
    if (!ready && last_sample > 0) {
      ready = true;
      std::printf("READY\n");
      std::fflush(stdout);
    }
    const bool silent = ready && t - last_sample > 1000;  // the writer is gone
    if (silent || g_stop || t - t0 > a.timeout_s * 1000) break;
  }
  std::lock_guard<std::mutex> lock(mutex);
  auto first_after = [&](const std::vector<double>& v) {
    for (double x : v)
      if (x > last_sample) return x - last_sample;
    return -1.0;
  };
  const double d = first_after(deadline_events), l = first_after(lost_events);
  const double dmax = a.deadline_ms + a.slack_ms, lmax = a.lease_ms + a.slack_ms;
  std::printf(
      "deadline_missed_after_ms %.1f (limit %.0f)  liveliness_lost_after_ms %.1f "
      "(limit %.0f)  deadline_events %zu\n",
      d, dmax, l, lmax, deadline_events.size());
  const bool ok = ready && d >= 0 && d <= dmax && l >= 0 && l <= lmax;
  std::printf(ok ? "FAULT PASSED\n" : "FAULT FAILED\n");
  return ok ? 0 : 1;
}

// ---- owner: exclusive ownership hand-over
// --------------------------------------------------------
int run_owner(bus::Participant& p, const Args& a) {
  std::mutex mutex;
  std::vector<std::pair<double, std::uint32_t>> seen;
  seen.reserve(100000);
  bus::ReaderOptions<bus::MotorCommand> o;
  o.qos = qos_for(bus::TypeId::kMotorCommand, a);
  o.topic = name_for(bus::TypeId::kMotorCommand, a);
  o.on_sample = [&](const bus::MotorCommand& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m.finger == 1 && seen.size() < seen.capacity())
      seen.emplace_back(now_ms(), m.controller_id);
  };
  bus::Reader<bus::MotorCommand> reader(p, o);
  const auto strong = static_cast<std::uint32_t>(a.strong),
             weak = static_cast<std::uint32_t>(a.weak);
  const double t0 = now_ms();
  double ready_at = -1;
  int result = -1;
  while (result < 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::lock_guard<std::mutex> lock(mutex);
    const double t = now_ms();
    if (g_stop || t - t0 > a.timeout_s * 1000) {
      std::printf("OWNER FAILED: timeout (ready %s, %zu samples)\n", ready_at > 0 ? "yes" : "no",
                  seen.size());
      result = 1;
      break;
    }
    if (ready_at < 0) {
      // Ready once the strong writer alone has been received for 500 ms.
      double first_strong = -1;  // start of the current run of strong-only samples
      for (auto& [ts, id] : seen) {
        if (id == strong && first_strong < 0) first_strong = ts;
        if (id == weak) first_strong = -1;
      }
      if (first_strong > 0 && t - first_strong > 500) {
        ready_at = t;
        std::printf("READY owner %u\n", strong);
        std::fflush(stdout);
      }
      continue;
    }
    double last_strong = -1;
    for (auto& [ts, id] : seen) {
      if (ts < ready_at - 500) continue;
      if (id == strong) last_strong = ts;
      if (id == weak && ts > ready_at) {
        const double gap = ts - last_strong;
        const bool ok = last_strong > 0 && gap <= a.lease_ms + a.slack_ms;
        std::printf("owner %u -> %u after %.1f ms without the strong writer (limit %.0f)\n", strong,
                    weak, gap, a.lease_ms + a.slack_ms);
        std::printf(ok ? "OWNER PASSED\n" : "OWNER FAILED\n");
        result = ok ? 0 : 1;
        break;
      }
      if (id == weak) {
        std::printf("OWNER FAILED: weak writer's sample delivered while the strong one lived\n");
        result = 1;
        break;
      }
    }
  }
  return result;
}

int run_incompat(bus::Participant& p, const Args& a) {
  std::atomic<int> hits{0};
  std::string policy;
  std::mutex mutex;
  bus::Trigger trigger;
  const bus::TypeId t = selected(a).front();
  return bus::visit_type(t, [&](auto tag) {
    using T = decltype(tag);
    bus::ReaderOptions<T> o;
    o.qos = qos_for(t, a);
    o.topic = name_for(t, a);
    o.on_status = [&](const bus::StatusEvent& e) {
      if (e.kind != bus::StatusKind::kRequestedIncompatibleQos) return;
      {
        std::lock_guard<std::mutex> lock(mutex);
        policy = e.policy;
      }
      hits++;
      trigger.notify();
    };
    bus::Reader<T> reader(p, o);
    (void)trigger.wait_for(
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a.timeout_s)),
        [&] { return hits > 0 || g_stop; });
    std::lock_guard<std::mutex> lock(mutex);
    const bool ok = hits > 0 && policy == a.expect_policy;
    std::printf("incompatible events %d, policy '%s' (expected %s): %s\n", hits.load(),
                policy.c_str(), a.expect_policy.c_str(),
                ok ? "INCOMPAT PASSED" : "INCOMPAT FAILED");
    return ok ? 0 : 1;
  });
}

// Heap allocations per write and per received sample, writer and reader in this process
// (steady state after 200 samples). Figures for docs/bus.md; nothing is asserted.
int run_alloc(bus::Participant& p, const Args& a) {
  bus::WriterOptions wo;
  wo.topic = "test/alloc";
  bus::Writer<bus::TrajectoryWindow> w(p, wo);
  bus::ReaderOptions<bus::TrajectoryWindow> ro;
  ro.topic = "test/alloc";
  bus::Trigger trigger;
  ro.trigger = &trigger;
  bus::Reader<bus::TrajectoryWindow> r(p, ro);
  auto m = digitus::bus::testing::make_sample<bus::TrajectoryWindow>(1, 1);
  const auto end = Clock::now() + std::chrono::seconds(10);
  while (r.status().matched() == 0 && Clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  auto cycle = [&](int n) {
    bus::TrajectoryWindow got;
    for (int i = 0; i < n; ++i) {
      ++m.tick;
      (void)w.write(m);
      (void)trigger.wait_for(std::chrono::milliseconds(100), [&] { return r.take_new(got); });
    }
  };
  cycle(200);
  const std::uint64_t received0 = r.received();
  const long before = g_allocations.load();
  const int n = 1000;
  cycle(n);
  const long allocs = g_allocations.load() - before;
  std::printf("%s: %.2f heap allocations per write+receive (%d writes, %llu received)\n",
              bus::to_string(p.vendor()), static_cast<double>(allocs) / n, n,
              static_cast<unsigned long long>(r.received() - received0));
  (void)a;
  return 0;
}

int run_bad_write(bus::Participant& p, const Args&) {
  bus::Writer<bus::TrajectoryWindow> w(p);
  bus::TrajectoryWindow m = digitus::bus::testing::make_sample<bus::TrajectoryWindow>(0, 1);
  m.setpoints_deg.size = bus::kMaxWindow + 1;
  const bus::WriteStatus s = w.write(m);
  std::printf("write of %u set points (bound %zu): %s\n", m.setpoints_deg.size, bus::kMaxWindow,
              bus::to_string(s));
  return s == bus::WriteStatus::kTooLong ? 0 : 1;
}

// A reader destroyed while its data callback runs: the destructor returns only after the
// callback has finished, and no callback runs after it (the Fast DDS adapter's Gate, Cyclone's
// dds_delete). The writer writes from its own thread, so a vendor that delivers in the
// writer's thread (intra-process) is covered as well as one with a listener thread.
int run_teardown(bus::Participant& p, const Args&) {
  using Clock = std::chrono::steady_clock;
  bus::Writer<bus::MotorCommand> w(p);
  std::atomic<int> calls{0};
  std::atomic<bool> inside{false}, finished{false}, stop_writing{false};
  bus::ReaderOptions<bus::MotorCommand> o;
  o.on_sample = [&](const bus::MotorCommand&) {
    if (calls.fetch_add(1) != 0) return;
    inside = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    finished = true;
  };
  auto r = std::make_unique<bus::Reader<bus::MotorCommand>>(p, o);
  std::thread writer([&] {
    bus::MotorCommand c;
    c.finger = 1;
    for (std::uint64_t k = 1; !stop_writing.load(); ++k) {
      c.tick = k;
      c.seq = k;
      (void)w.write(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const auto t0 = Clock::now();
  while (!inside.load() && Clock::now() - t0 < std::chrono::seconds(20))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  int rc = 0;
  if (!inside.load()) {
    std::printf("FAIL: no sample reached the reader in 20 s\n");
    rc = 1;
  } else {
    const auto d0 = Clock::now();
    r.reset();  // the callback is asleep inside
    const bool done_at_return = finished.load();
    const double waited_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - d0).count();
    const int calls_at_return = calls.load();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the writer goes on
    const int calls_after = calls.load() - calls_at_return;
    std::printf("%s: reader destroyed during its callback; the destructor waited %.1f ms, "
                "callback finished before it returned: %s, callbacks after it: %d\n",
                bus::to_string(p.vendor()), waited_ms, done_at_return ? "yes" : "NO",
                calls_after);
    if (!done_at_return || calls_after != 0) rc = 1;
  }
  stop_writing = true;
  writer.join();
  return rc;
}

// batch-writer: rounds of the six fingers' FingerStates written with Send::kBatch, then a
// 150 ms pause, then flush(). Each sample carries its write time (stamp_ns, steady clock,
// the same in every process of the machine).
int run_batch_writer(bus::Participant& p, const Args& a) {
  bus::Writer<bus::FingerState> w(p);
  const auto t0 = Clock::now();
  while (w.status().matched() < 1 && Clock::now() - t0 < std::chrono::duration<double>(a.timeout_s))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the reader's side matched too
  for (std::uint64_t round = 1; round <= 5 && !g_stop; ++round) {
    for (std::uint8_t f = 0; f < bus::kFingerCount; ++f) {
      bus::FingerState st;
      st.finger = f;
      st.tick = round;
      st.seq = round;
      st.stamp_ns = static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
              .count());
      if (w.write(st, bus::Writer<bus::FingerState>::Send::kBatch) != bus::WriteStatus::kOk) {
        std::printf("FAIL: batched write failed\n");
        return 1;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    w.flush();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  return 0;
}

// batch-reader: per round, the six samples must all arrive; "held" = the first arrived
// >= 100 ms after its write (it waited for flush), spread = last - first arrival.
int run_batch_reader(bus::Participant& p, const Args& a) {
  std::mutex m;
  std::vector<std::pair<bus::FingerState, std::uint64_t>> got;
  bus::ReaderOptions<bus::FingerState> o;
  o.queue_depth = 64;
  o.on_sample = [&](const bus::FingerState& st, const bus::SampleInfo&) {
    const auto rx = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
            .count());
    std::lock_guard<std::mutex> g(m);
    got.emplace_back(st, rx);
  };
  bus::Reader<bus::FingerState> r(p, o);
  std::printf("READY\n");
  std::fflush(stdout);
  const auto t0 = Clock::now();
  for (;;) {
    {
      std::lock_guard<std::mutex> g(m);
      if (got.size() >= 5 * bus::kFingerCount) break;
    }
    if (g_stop || Clock::now() - t0 > std::chrono::duration<double>(a.timeout_s)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> g(m);
  int rc = 0;
  const bool want_held = a.expect_held == "yes";
  for (std::uint64_t round = 1; round <= 5; ++round) {
    int n = 0;
    double first = 1e18, last = 0, held_ms = 1e18;
    for (const auto& [st, rx] : got) {
      if (st.tick != round) continue;
      ++n;
      first = std::min(first, static_cast<double>(rx));
      last = std::max(last, static_cast<double>(rx));
      held_ms = std::min(held_ms, (static_cast<double>(rx) - static_cast<double>(st.stamp_ns)) * 1e-6);
    }
    const double spread_ms = n > 0 ? (last - first) * 1e-6 : 0;
    const bool held = n > 0 && held_ms >= 100.0;
    std::printf("round %llu: %d of 6 samples, first after %.1f ms (held until flush: %s), "
                "spread %.2f ms\n",
                static_cast<unsigned long long>(round), n, n > 0 ? held_ms : -1.0,
                held ? "yes" : "no", spread_ms);
    if (n != static_cast<int>(bus::kFingerCount)) rc = 1;
    if (held != want_held) rc = 1;
  }
  std::printf("%s (expected held until flush: %s)\n", rc == 0 ? "PASS" : "FAIL", a.expect_held.c_str());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"digitus-bus-probe: multi-process test helper of the bus"};
  bus::BusCli bus_cli;
  Args a;
  bus::add_bus_options(app, bus_cli);
  app.add_option("--role", a.role, "writer|check|fault|owner|incompat|bad-write|alloc|teardown|batch-writer|batch-reader");
  app.add_option("--topic", a.topic, "topic name from the table, or 'all'");
  app.add_option("--topic-name", a.topic_name, "DDS topic name override");
  app.add_option("--period-ms", a.period_ms);
  app.add_option("--timeout-s", a.timeout_s, "run time of a writer / patience of a reader");
  app.add_option("--deadline-ms", a.deadline_ms);
  app.add_option("--lease-ms", a.lease_ms);
  app.add_option("--slack-ms", a.slack_ms);
  app.add_flag("--reliable", a.reliable);
  app.add_flag("--best-effort", a.best_effort);
  app.add_flag("--exclusive", a.exclusive);
  app.add_option("--strength", a.strength, "ownership strength (also the controller_id written)");
  app.add_option("--only-key", a.only_key);
  app.add_option("--strong", a.strong);
  app.add_option("--weak", a.weak);
  app.add_option("--expect-policy", a.expect_policy);
  app.add_option("--expect-held", a.expect_held, "batch-reader: yes|no")
      ->check(CLI::IsMember({"yes", "no"}));
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-bus-probe"); rc >= 0) return rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    bus::Participant p(bus_cli.finish("digitus-bus-probe"));
    if (a.role == "writer") return run_writer(p, a);
    if (a.role == "check") return run_check(p, a);
    if (a.role == "fault") return run_fault(p, a);
    if (a.role == "owner") return run_owner(p, a);
    if (a.role == "incompat") return run_incompat(p, a);
    if (a.role == "bad-write") return run_bad_write(p, a);
    if (a.role == "alloc") return run_alloc(p, a);
    if (a.role == "teardown") return run_teardown(p, a);
    if (a.role == "batch-writer") return run_batch_writer(p, a);
    if (a.role == "batch-reader") return run_batch_reader(p, a);
    throw digitus::ConfigError("unknown --role '" + a.role + "'");
  } catch (const digitus::Error& e) {
    std::fprintf(stderr, "digitus-bus-probe: error: %s\n", e.what());
    return 2;
  }
}
