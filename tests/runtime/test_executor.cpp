// node::Executor over the fake bus: steps on inputs, re-arms its wait when an input brings the
// node's deadline closer, timer ticks with lateness, listener dispatch on the delivering thread,
// NodeStatus at its cadence with the node's mode and text.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include <catch2/catch.hpp>

#include "digitus/bus/participant.hpp"
#include "digitus/node/executor.hpp"
#include "fake_bus.hpp"

using namespace digitus;
using Clock = std::chrono::steady_clock;

namespace {
bus::Participant fake(int domain) { return test::fake_bus(domain); }
}  // namespace

TEST_CASE("executor: an input wakes the step (without one it runs at the deadline)") {
  bus::Participant p = fake(201);
  node::ExecutorOptions o;
  o.name = "exec_test";
  node::Executor ex(p, o);
  bus::LatestValue<bus::SimClock> in;
  bus::SimClock got{};
  bool pending = false;
  int inputs = 0, deadlines = 0;
  ex.set_ready([&] {  // true while work is pending (the executor may ask more than once)
    bus::SimClock c;
    if (in.take_new(c)) {
      got = c;
      pending = true;
    }
    return pending;
  });
  ex.set_step([&](const node::StepContext& c) {
    (c.wake == node::Wake::kInput ? inputs : deadlines)++;
    const bool worked = pending;
    pending = false;
    return worked;
  });
  bus::ReaderOptions<bus::SimClock> ro;
  ro.on_sample = [&](const bus::SimClock& m) { in.publish(m); };
  bus::Reader<bus::SimClock> r(p, ex.input(ro));
  bus::Writer<bus::SimClock> w(p);
  bus::SimClock c;
  c.tick = 7;
  REQUIRE(w.write(c) == bus::WriteStatus::kOk);
  CHECK(ex.spin_once(node::now_ns() + 2'000'000'000ULL));
  CHECK(inputs == 1);
  CHECK(got.tick == 7);
  CHECK_FALSE(ex.spin_once(node::now_ns() + 1'000'000ULL));  // nothing came: the deadline
  CHECK(deadlines == 1);
  CHECK(ex.step_stats().summary().count == 1);  // only the step that did work
}

TEST_CASE("executor: an input that brings the node's own deadline closer ends the wait") {
  // The node's deadline starts 100 ms after an input (a window wait); the executor was asked
  // to wait up to 5 s. The step must come at the node's deadline, long before the 5 s.
  bus::Participant p = fake(202);
  node::ExecutorOptions o;
  o.name = "exec_rearm";
  node::Executor ex(p, o);
  std::atomic<std::uint64_t> arrived{0};
  std::uint64_t pending_since = 0;
  bool stepped = false;
  ex.set_ready([&] {
    if (pending_since == 0 && arrived.load() != 0) pending_since = arrived.load();
    return false;  // never ready by input: only the deadline releases it
  });
  ex.set_next_wake([&] { return pending_since == 0 ? 0 : pending_since + 100'000'000ULL; });
  ex.set_step([&](const node::StepContext&) {
    stepped = pending_since != 0 && node::now_ns() >= pending_since + 100'000'000ULL;
    return stepped;
  });
  bus::ReaderOptions<bus::SimClock> ro;
  ro.on_sample = [&](const bus::SimClock&) { arrived.store(node::now_ns()); };
  bus::Reader<bus::SimClock> r(p, ex.input(ro));
  bus::Writer<bus::SimClock> w(p);
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)w.write(bus::SimClock{});
  });
  const auto t0 = Clock::now();
  (void)ex.spin_once(node::now_ns() + 5'000'000'000ULL);
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  writer.join();
  CHECK(stepped);
  CHECK(waited < 2.5);  // the node's 120 ms, not the 5 s the caller allowed
}

TEST_CASE("executor: timer ticks on absolute deadlines with their lateness") {
  bus::Participant p = fake(203);
  node::ExecutorOptions o;
  o.name = "exec_timer";
  o.period_s = 0.005;
  node::Executor ex(p, o);
  std::vector<std::uint64_t> ticks;
  ex.set_step([&](const node::StepContext& c) {
    if (c.wake != node::Wake::kTimer) return false;
    CHECK(c.timer_lateness_ns >= 0);
    ticks.push_back(c.timer_tick);
    return true;
  });
  const std::uint64_t end = node::now_ns() + 100'000'000ULL;
  while (ticks.size() < 5) (void)ex.spin_once(end);
  CHECK(ticks == std::vector<std::uint64_t>{0, 1, 2, 3, 4});
  CHECK(ex.lateness().summary().count == 5);
}

TEST_CASE("executor: a tick later than a period - catch up, or skip on the grid") {
  // Tick 1's step takes 12 ms at a 5 ms period: the deadlines of ticks 2 and (by then) 3 pass.
  // kCatchUp runs them back to back; kSkip runs the next one and says how many it skipped,
  // counting them in timer_tick. Invariants only: a loaded machine may add lateness anywhere.
  const bool skip = GENERATE(false, true);
  bus::Participant p = fake(skip ? 207 : 206);
  node::ExecutorOptions o;
  o.name = "exec_overrun";
  o.period_s = 0.005;
  o.overrun = skip ? node::TimerOverrun::kSkip : node::TimerOverrun::kCatchUp;
  node::Executor ex(p, o);
  std::vector<std::uint64_t> ticks, skipped;
  ex.set_step([&](const node::StepContext& c) {
    if (c.wake != node::Wake::kTimer) return false;
    ticks.push_back(c.timer_tick);
    skipped.push_back(c.skipped_ticks);
    if (ticks.size() == 2) std::this_thread::sleep_for(std::chrono::milliseconds(12));
    return true;
  });
  const std::uint64_t end = node::now_ns() + 2'000'000'000ULL;
  while (ticks.size() < 6 && node::now_ns() < end) (void)ex.spin_once(end);
  REQUIRE(ticks.size() == 6);
  CHECK(ticks[0] == 0);
  for (std::size_t i = 1; i < ticks.size(); ++i) CHECK(ticks[i] == ticks[i - 1] + 1 + skipped[i - 1]);
  if (skip) {
    CHECK(skipped[2] >= 1);  // the wake after the long step: at least tick 3's deadline passed
  } else {
    CHECK(ticks == std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5});
    CHECK(std::all_of(skipped.begin(), skipped.end(), [](std::uint64_t n) { return n == 0; }));
  }
}

TEST_CASE("executor: listener dispatch steps on the thread that delivered the input") {
  bus::Participant p = fake(204);
  node::ExecutorOptions o;
  o.name = "exec_listener";
  o.dispatch = node::Dispatch::kListener;
  node::Executor ex(p, o);
  bus::LatestValue<bus::SimClock> in;
  std::thread::id step_thread;
  bool pending = false;
  ex.set_ready([&] {
    bus::SimClock c;
    if (in.take_new(c)) pending = true;
    return pending;
  });
  ex.set_step([&](const node::StepContext& c) {
    step_thread = std::this_thread::get_id();
    pending = false;
    return c.wake == node::Wake::kInput;
  });
  bus::ReaderOptions<bus::SimClock> ro;
  ro.on_sample = [&](const bus::SimClock& m) { in.publish(m); };
  bus::Reader<bus::SimClock> r(p, ex.input(ro));
  bus::Writer<bus::SimClock> w(p);
  std::thread::id writer_thread;
  std::thread t([&] {
    writer_thread = std::this_thread::get_id();
    (void)w.write(bus::SimClock{});  // the fake vendor delivers on the writer's thread
  });
  t.join();
  CHECK(step_thread == writer_thread);
  CHECK(ex.step_stats().summary().count == 1);
}

TEST_CASE("executor: NodeStatus carries the mode and text and deadline misses of the node") {
  bus::Participant p = fake(205);
  node::ExecutorOptions o;
  o.name = "exec_status";
  node::Executor ex(p, o);
  std::uint64_t misses = 4;
  ex.set_deadline_misses(&misses);
  ex.set_status([](bus::NodeStatus& s) {
    s.mode = bus::NodeStatus::kDegraded;
    (void)s.text.assign("holding");
  });
  const bus::NodeStatus st = ex.make_status();
  CHECK(st.node.view() == "exec_status");
  CHECK(st.mode == bus::NodeStatus::kDegraded);
  CHECK(st.text.view() == "holding");
  CHECK(st.deadline_misses == 4);
  CHECK_THROWS_AS(node::Executor(p,
                                 [] {
                                   node::ExecutorOptions bad;
                                   bad.name = "x";
                                   bad.status_period_s = 0;
                                   return bad;
                                 }()),
                  ConfigError);
}
