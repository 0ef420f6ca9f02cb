// GatewayCore: every rule of docs/gateway.md, checked by direct calls with hand-computed
// expectations (calibration closed form, tick arithmetic, rate-limit sequence).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "digitus/common/error.hpp"
#include "digitus/gateway/gateway_core.hpp"

using namespace digitus;
using gateway::FingerMode;
using gateway::GatewayConfig;
using gateway::GatewayCore;
using gateway::Verdict;

namespace {
constexpr std::uint64_t kTsNs = 10'000'000;  // 10 ms

struct Rig {
  explicit Rig(GatewayConfig c = {}) : core(c) {}
  GatewayCore core;
  std::array<bus::FingerState, 6> states{};
  std::uint64_t now = 1'000'000'000;
  std::uint64_t seq[8] = {};  // index 6: the out-of-range finger id
  void encoder(std::uint64_t tick, std::array<std::int32_t, 6> counts = {}) {
    bus::EncoderSample e;
    e.tick = tick;
    e.counts = counts;
    REQUIRE(core.on_encoder(e, now, states));
  }
  Verdict cmd(std::uint8_t f, std::uint64_t tick, double duty, std::uint32_t id = 7) {
    bus::MotorCommand c;
    c.finger = f;
    c.tick = tick;
    c.duty_pct = duty;
    c.seq = ++seq[f];
    c.controller_id = id;
    return core.on_command(c, now, id);  // writer id = controller id here
  }
  Verdict cmd_seq(std::uint8_t f, std::uint64_t tick, double duty, std::uint64_t s,
                  std::uint32_t id = 7) {
    bus::MotorCommand c;
    c.finger = f;
    c.tick = tick;
    c.duty_pct = duty;
    c.seq = s;
    c.controller_id = id;
    return core.on_command(c, now, id);
  }
  double act(std::size_t f) const {
    bus::Actuation a;
    core.actuation(a);
    return a.duty_pct[f];
  }
};

// Finger 3 owned by id 7 (tick 0 answered at t0), then the samples of ticks 1 and 2 at t0 + Ts
// and t0 + 2 Ts, and tick 3's at t0 + 2.5 Ts (a plant catching up) with no command: returns t0.
std::uint64_t behind_by_two_ticks(Rig& r) {
  r.encoder(0);
  REQUIRE(r.cmd(3, 0, 40.0) == Verdict::kAccepted);
  const std::uint64_t t0 = r.now;
  r.now = t0 + kTsNs;
  r.encoder(1);
  r.now = t0 + 2 * kTsNs;
  r.encoder(2);
  r.now = t0 + 2 * kTsNs + kTsNs / 2;
  r.encoder(3);
  return t0;
}

GatewayConfig lockstep_cfg() {
  GatewayConfig c;
  c.mode = gateway::ClockMode::kLockstep;
  return c;
}

// Lockstep, the index finger only, lockstep_deadline_s 0.5.
GatewayConfig lockstep_index_cfg() {
  GatewayConfig c = lockstep_cfg();
  c.lockstep_deadline_s = 0.5;
  c.active = {false, true, false, false, false, false};
  return c;
}

// Index owned by controller 7 (duty 10 for tick 0), then tick 1's sample: its answer is due.
void index_owned_tick1_due(Rig& r) {
  r.encoder(0);
  REQUIRE(r.cmd(1, 0, 10.0) == Verdict::kAccepted);
  r.now += kTsNs;
  r.encoder(1);
}
}  // namespace

TEST_CASE("encoder counts are calibrated to degrees (360/250 per count) and velocity") {
  Rig r;
  r.encoder(0, {0, 10, -3, 250, 125, 1});
  CHECK(r.states[1].position_deg == Approx(10 * 360.0 / 250.0).epsilon(1e-15));
  CHECK(r.states[2].position_deg == Approx(-3 * 1.44).epsilon(1e-15));
  CHECK(r.states[3].position_deg == Approx(360.0).epsilon(1e-15));
  CHECK(r.states[3].tick == 0);
  CHECK(r.states[5].finger == 5);
  r.now += kTsNs;
  r.encoder(1, {0, 20, -3, 250, 125, 1});
  CHECK(r.states[1].velocity_deg_s == Approx(10 * 1.44 / 0.01));
  // An older tick is ignored.
  bus::EncoderSample old;
  old.tick = 0;
  CHECK_FALSE(r.core.on_encoder(old, r.now, r.states));
}

TEST_CASE("a valid command is forwarded - lockstep waits for every active finger") {
  GatewayConfig c = lockstep_cfg();
  c.active = {false, true, true, false, false, false};
  Rig r(c);
  r.encoder(0);
  CHECK_FALSE(r.core.ready(r.now));
  CHECK(r.cmd(1, 0, 12.5) == Verdict::kAccepted);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  CHECK_FALSE(r.core.ready(r.now));  // middle still missing
  CHECK(r.cmd(2, 0, 4.0) == Verdict::kAccepted);
  CHECK(r.core.ready(r.now));
  CHECK(r.act(1) == 12.5);
  CHECK(r.act(2) == 4.0);
  CHECK(r.act(0) == 0.0);  // inactive
  CHECK(r.cmd(0, 0, 5.0) == Verdict::kUnknownFinger);
  CHECK(r.cmd(6, 0, 5.0) == Verdict::kUnknownFinger);
  bus::GatewayStatus s;
  r.core.status(s);
  CHECK(s.invalid_commands == 2);
  CHECK(s.mode[1] == 1);
  CHECK(s.mode[0] == 0);
}

TEST_CASE("invalid commands are rejected - counted - and never reach the actuation") {
  Rig r;  // wall mode: tick k or k-1 accepted
  r.encoder(10);
  REQUIRE(r.cmd(1, 10, 20.0) == Verdict::kAccepted);
  r.now += kTsNs;
  r.encoder(11);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(r.cmd(1, 11, nan) == Verdict::kNotFinite);
  CHECK(r.cmd(1, 11, -inf) == Verdict::kNotFinite);
  CHECK(r.cmd(1, 11, 100.5) == Verdict::kOutOfRange);
  CHECK(r.cmd(1, 11, -250.0) == Verdict::kOutOfRange);
  CHECK(r.cmd(1, 9, 30.0) == Verdict::kStale);                  // k-2
  CHECK(r.cmd(1, 10, 30.0) == Verdict::kStale);                 // k-1 but already commanded
  CHECK(r.cmd(1, 12, 30.0) == Verdict::kFuture);                // ahead of the plant
  CHECK(r.cmd_seq(1, 11, 30.0, 1) == Verdict::kOutOfSequence);  // seq went back
  CHECK(r.cmd(1, 11, 30.0, 99) == Verdict::kWrongOwner);        // another writer, owner live
  CHECK(r.act(1) == 20.0);                                      // still the last valid value
  const auto& n = r.core.counters(1);
  CHECK(n.invalid == 7);  // nan, inf, 2x range, future, sequence, owner
  CHECK(n.stale == 2);
  CHECK(n.out_of_sequence == 1);
  CHECK(n.wrong_owner == 1);
  CHECK(n.accepted == 1);
  bus::GatewayStatus s;
  r.core.status(s);
  CHECK(s.invalid_commands == 7);
  CHECK(s.stale_commands == 2);
  CHECK(r.cmd(1, 11, 30.0) == Verdict::kAccepted);
  CHECK(r.act(1) == 30.0);
}

TEST_CASE("lockstep accepts only the current tick") {
  Rig r(lockstep_cfg());
  r.encoder(5);
  CHECK(r.cmd(2, 4, 1.0) == Verdict::kStale);
  CHECK(r.cmd(2, 5, 1.0) == Verdict::kAccepted);
  CHECK(r.cmd(2, 5, 2.0) == Verdict::kStale);  // a second command for the same tick
}

TEST_CASE("no encoder sample yet - commands are rejected") {
  Rig r;
  CHECK(r.cmd(1, 0, 1.0) == Verdict::kNoState);
  CHECK(r.core.counters(1).invalid == 1);
}

TEST_CASE("deadline miss -> SAFE once 2 Ts pass without a valid command") {
  Rig r;
  r.encoder(0);
  REQUIRE(r.cmd(3, 0, 40.0) == Verdict::kAccepted);
  const std::uint64_t t0 = r.now;
  // No new plant tick: nothing is due, however long (the controller is not blamed).
  CHECK(r.core.check_deadlines(t0 + 50 * kTsNs) == 0);
  r.now = t0 + kTsNs;
  r.encoder(1);  // tick 1 due: its command must come within 2 Ts of this sample
  CHECK(r.core.check_deadlines(t0 + 3 * kTsNs) == 0);  // exactly at the deadline: still ok
  CHECK(r.core.mode(3) == FingerMode::kActive);
  CHECK(r.core.check_deadlines(t0 + 3 * kTsNs + 1) == 1);
  CHECK(r.core.mode(3) == FingerMode::kSafe);
  CHECK(r.core.safe_cause(3) == gateway::SafeCause::kDeadline);
  CHECK(r.act(3) == 0.0);
  CHECK(r.core.counters(3).deadline_misses == 1);
  CHECK(r.core.counters(3).safe_transitions == 1);
  // Other fingers (never commanded) are still within the start-up grace.
  CHECK(r.core.mode(1) == FingerMode::kOff);
}

TEST_CASE("a late command answers its tick - the deadline moves to the next tick's sample") {
  // A machine stall delays the controller's command for tick 1 past the samples of ticks 2
  // and 3 (the plant's catch-up): too late to apply (stale), but tick 1 was answered 1.8 Ts
  // after its sample, within its 2 Ts. The deadline now runs from tick 2's sample.
  Rig r;
  const std::uint64_t t0 = behind_by_two_ticks(r);
  r.now = t0 + 2 * kTsNs + 8 * kTsNs / 10;
  CHECK(r.cmd(3, 1, 41.0) == Verdict::kStale);
  CHECK(r.act(3) == 40.0);  // not applied
  // Tick 1's deadline (t0 + 3 Ts) has passed; tick 2's (t0 + 4 Ts) has not.
  CHECK(r.core.check_deadlines(t0 + 3 * kTsNs + kTsNs / 2) == 0);
  CHECK(r.core.mode(3) == FingerMode::kActive);
  SECTION("the next command answers the current tick: nothing is due") {
    r.now = t0 + 3 * kTsNs + 9 * kTsNs / 10;
    CHECK(r.cmd(3, 3, 42.0) == Verdict::kAccepted);
    CHECK(r.core.check_deadlines(t0 + 20 * kTsNs) == 0);
    CHECK(r.core.mode(3) == FingerMode::kActive);
  }
  SECTION("no further command: SAFE at tick 2's deadline, not later") {
    CHECK(r.core.check_deadlines(t0 + 4 * kTsNs) == 0);
    CHECK(r.core.check_deadlines(t0 + 4 * kTsNs + 1) == 1);
    CHECK(r.core.safe_cause(3) == gateway::SafeCause::kDeadline);
  }
  SECTION("a command for the previous tick (applied in wall mode) leaves the current tick due") {
    r.now = t0 + 3 * kTsNs;
    CHECK(r.cmd(3, 2, 42.0) == Verdict::kAccepted);
    // tick 3's sample came at t0 + 2.5 Ts: due at t0 + 4.5 Ts
    CHECK(r.core.check_deadlines(t0 + 4 * kTsNs + kTsNs / 2) == 0);
    CHECK(r.core.check_deadlines(t0 + 4 * kTsNs + kTsNs / 2 + 1) == 1);
  }
}

TEST_CASE("a gateway that did not run (a machine stall) does not count that time") {
  // The loop steps every Ts/4; then nothing runs for 5 Ts (the whole machine stopped, the
  // controller with it). Times worked by hand: tick 1's sample at t1, the stall from t1 to
  // t1 + 5 Ts; the watchdog counts only Ts/2 of it, so the 2 Ts deadline ends at t1 + 6.5 Ts.
  Rig r;
  const std::uint64_t q = kTsNs / 4;
  auto watch_to = [&](std::uint64_t until) {  // the executor's steps, every Ts/4
    int n = 0;
    for (std::uint64_t t = r.now + q; t <= until; t += q) {
      CHECK(r.core.watching(t) == 0);
      n += r.core.check_deadlines(t);
    }
    r.now = until;
    return n;
  };
  CHECK(r.core.watching(r.now) == 0);  // the first call: nothing to compare with
  r.encoder(0);
  REQUIRE(r.cmd(3, 0, 40.0) == Verdict::kAccepted);
  CHECK(watch_to(r.now + kTsNs) == 0);
  const std::uint64_t t1 = r.now;
  r.encoder(1);  // tick 1 due; then the stall
  r.now = t1 + 5 * kTsNs;
  CHECK(r.core.watching(r.now) == 50'000'000);  // the gap: 5 Ts
  CHECK(r.core.check_deadlines(r.now) == 0);    // 0.5 Ts counted of the 2 Ts
  CHECK(r.core.mode(3) == FingerMode::kActive);
  CHECK(r.core.blind_gaps() == 1);
  CHECK(r.core.blind_ns() == 45'000'000);  // credited: 5 Ts - Ts/2
  CHECK(r.core.longest_gap_ns() == 50'000'000);
  SECTION("the controller answers once it runs again: no miss") {
    r.now += kTsNs / 10;
    CHECK(r.core.watching(r.now) == 0);
    CHECK(r.cmd(3, 1, 41.0) == Verdict::kAccepted);
    CHECK(watch_to(t1 + 20 * kTsNs) == 0);
    CHECK(r.core.counters(3).deadline_misses == 0);
    CHECK(r.act(3) == 41.0);
  }
  SECTION("a controller that died is SAFE at t1 + 6.5 Ts, not later") {
    CHECK(watch_to(t1 + 6 * kTsNs + kTsNs / 2) == 0);
    CHECK(r.core.mode(3) == FingerMode::kActive);
    CHECK(r.core.watching(r.now + 1) == 0);
    CHECK(r.core.check_deadlines(r.now + 1) == 1);
    CHECK(r.core.safe_cause(3) == gateway::SafeCause::kDeadline);
  }
  SECTION("a gap of Ts/2 is the promised cadence: nothing credited") {
    CHECK(r.core.watching(r.now + kTsNs / 2) == 0);
    CHECK(r.core.watching(r.now + kTsNs / 2 + kTsNs / 2 + 1) == kTsNs / 2 + 1);  // 1 ns beyond
    CHECK(r.core.watching(r.now) == 0);  // time never runs back
    CHECK(r.core.blind_gaps() == 2);
    CHECK(r.core.blind_ns() == 45'000'001);  // 1 ns credited
    CHECK(r.core.longest_gap_ns() == 50'000'000);
  }
}

TEST_CASE("time a CPU did not run moves the deadline, each instant once, up to the cap") {
  // Ts 10 ms, deadline 2 Ts, cpu_stall_credit_s 15 ms. Tick 1's sample at t1 (due t1 + 2 Ts);
  // a CPU stops from t1 + 5 ms. The watch reports the stall in progress at every step and the
  // completed one after: the same instants again and again, counted once. Times worked by
  // hand below.
  GatewayConfig c;
  c.cpu_stall_credit_s = 0.015;
  Rig r(c);
  const std::uint64_t ms = 1'000'000;
  r.encoder(0);
  REQUIRE(r.cmd(3, 0, 40.0) == Verdict::kAccepted);
  r.now += kTsNs;
  const std::uint64_t t1 = r.now;
  r.encoder(1);
  const std::uint64_t a = t1 + 5 * ms;  // the stall's start, as the watch reports it
  CHECK(r.core.credit_stall(a, t1 + 8 * ms) == 3 * ms);   // in progress at t1 + 8 ms
  CHECK(r.core.credit_stall(a, t1 + 12 * ms) == 4 * ms);  // still: only [8, 12] is new
  CHECK(r.core.credit_stall(a, t1 + 12 * ms) == 0);       // reported again: nothing new
  CHECK(r.core.credit_stall(t1, t1 + 6 * ms) == 0);       // inside what is credited
  CHECK(r.core.cpu_stall_ns() == 7 * ms);
  CHECK(r.core.cpu_stalls() == 2);
  // Credited 7 ms: tick 1 is due at t1 + 27 ms.
  CHECK(r.core.check_deadlines(t1 + 27 * ms) == 0);
  SECTION("a controller that does not answer goes SAFE when its credit is spent") {
    CHECK(r.core.check_deadlines(t1 + 27 * ms + 1) == 1);
    CHECK(r.core.safe_cause(3) == gateway::SafeCause::kDeadline);
  }
  SECTION("a stall without end is credited only up to the cap") {
    // The watch thread never runs again (a CPU held by a task above it: no credit beyond
    // 15 ms, so a hung controller is SAFE at t1 + 20 + 15 ms at the latest).
    CHECK(r.core.credit_stall(a, t1 + 100 * ms) == 88 * ms);  // counted, but not all given
    CHECK(r.core.check_deadlines(t1 + 35 * ms) == 0);
    CHECK(r.core.check_deadlines(t1 + 35 * ms + 1) == 1);
  }
  SECTION("a stall before a tick's sample does not move that tick's deadline") {
    REQUIRE(r.cmd(3, 1, 41.0) == Verdict::kAccepted);
    r.now = t1 + 30 * ms;
    r.encoder(2);  // due t1 + 50 ms; the stall ended at t1 + 12 ms
    CHECK(r.core.credit_stall(a, t1 + 12 * ms) == 0);
    CHECK(r.core.credit_stall(t1 + 20 * ms, t1 + 31 * ms) == 11 * ms);  // 1 ms of it after
    CHECK(r.core.check_deadlines(t1 + 51 * ms) == 0);
    CHECK(r.core.check_deadlines(t1 + 51 * ms + 1) == 1);
  }
  SECTION("the next tick's deadline keeps the credit its sample got") {
    // The stall goes on; tick 2's sample comes at t1 + 13 ms, in it; the CPU runs again at
    // t1 + 16 ms and the controller answers tick 1 at t1 + 17 ms: tick 2 is due from its
    // sample plus the 3 ms of the stall after it, t1 + 13 + 3 + 20 = t1 + 36 ms.
    r.now = t1 + 13 * ms;
    r.encoder(2);
    CHECK(r.core.credit_stall(a, t1 + 16 * ms) == 4 * ms);
    r.now = t1 + 17 * ms;
    (void)r.cmd(3, 1, 41.0);
    CHECK(r.core.check_deadlines(t1 + 36 * ms) == 0);
    CHECK(r.core.check_deadlines(t1 + 36 * ms + 1) == 1);
  }
}

TEST_CASE("time a CPU did not run is no credit with cpu_stall_credit_s 0, in lockstep, or "
          "inside the gateway's own blind time") {
  const std::uint64_t ms = 1'000'000;
  SECTION("cpu_stall_credit_s 0 (the default): no credit") {
    Rig r;
    r.encoder(0);
    REQUIRE(r.cmd(3, 0, 40.0) == Verdict::kAccepted);
    r.now += kTsNs;
    const std::uint64_t t1 = r.now;
    r.encoder(1);
    CHECK(r.core.credit_stall(t1, t1 + 10 * ms) == 0);
    CHECK(r.core.check_deadlines(t1 + 20 * ms + 1) == 1);
  }
  SECTION("lockstep keeps simulated time: no credit") {
    GatewayConfig c = lockstep_index_cfg();
    c.cpu_stall_credit_s = 0.01;
    Rig r(c);
    index_owned_tick1_due(r);
    CHECK(r.core.credit_stall(r.now, r.now + 10 * ms) == 0);
    CHECK(r.core.cpu_stall_ns() == 0);
  }
  SECTION("the gateway's own gap was credited already: not again") {
    GatewayConfig c;
    c.cpu_stall_credit_s = 0.015;
    Rig r(c);
    CHECK(r.core.watching(r.now) == 0);
    r.encoder(0);
    REQUIRE(r.cmd(3, 0, 40.0) == Verdict::kAccepted);
    const std::uint64_t t0 = r.now;
    r.now = t0 + 10 * ms;  // the gateway's own gap: 10 ms, 5 ms credited (the gap less Ts/2)
    CHECK(r.core.watching(r.now) == 10 * ms);
    r.encoder(1);
    CHECK(r.core.credit_stall(t0 + 2 * ms, t0 + 9 * ms) == 0);  // both CPUs stopped: seen
    CHECK(r.core.credit_stall(t0 + 2 * ms, t0 + 11 * ms) == 1 * ms);  // beyond the gap: 1 ms
    CHECK(r.core.check_deadlines(t0 + 31 * ms) == 0);  // tick 1 due at t0 + 10 + 20 + 1 ms
    CHECK(r.core.check_deadlines(t0 + 31 * ms + 1) == 1);
  }
}

TEST_CASE("cpu_stall_credit_s is refused outside 0..0.1 s, naming the field") {
  for (const double bad : {-0.001, 0.2, std::nan("")}) {
    GatewayConfig c;
    c.cpu_stall_credit_s = bad;
    CHECK_THROWS_WITH(GatewayCore(c), Catch::Contains("cpu_stall_credit_s"));
  }
}

TEST_CASE("a late command from another writer answers nothing") {
  Rig r;
  const std::uint64_t t0 = behind_by_two_ticks(r);  // owner: id 7
  CHECK(r.cmd(3, 1, 41.0, 9) == Verdict::kStale);
  CHECK(r.core.check_deadlines(t0 + 3 * kTsNs + 1) == 1);  // tick 1's deadline
  CHECK(r.core.mode(3) == FingerMode::kSafe);
}

TEST_CASE("lockstep - an ACTIVE finger waits lockstep_deadline_s of wall time, not 2 Ts") {
  Rig r(lockstep_index_cfg());
  index_owned_tick1_due(r);
  const std::uint64_t t1 = r.now;
  // A loaded machine: 200 ms (20 Ts) without the answer is no miss in lockstep.
  CHECK(r.core.check_deadlines(t1 + 20 * kTsNs) == 0);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  CHECK_FALSE(r.core.ready(t1 + 20 * kTsNs));  // the plant still waits for it
  CHECK(r.core.check_deadlines(t1 + 500'000'000) == 0);
  CHECK(r.core.check_deadlines(t1 + 500'000'001) == 1);  // dead: SAFE after 0.5 s
  CHECK(r.core.mode(1) == FingerMode::kSafe);
  CHECK(r.core.safe_cause(1) == gateway::SafeCause::kDeadline);
  GatewayConfig bad = lockstep_cfg();
  bad.lockstep_deadline_s = 0.0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("lockstep_deadline_s"));
}

TEST_CASE("lockstep - a lost liveliness is counted, the lockstep deadline decides") {
  Rig r(lockstep_index_cfg());
  index_owned_tick1_due(r);
  // The controller stopped past its lease (a loaded machine): it owns index, which stays
  // ACTIVE with its duty; the loss is counted.
  CHECK(r.core.on_liveliness_lost(7) == 1);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  CHECK(r.core.counters(1).liveliness_losses == 1);
  CHECK(r.act(1) == 10.0);
  // It answers tick 1 late in wall time: the run goes on as if nothing happened.
  r.now += 300'000'000;
  CHECK(r.cmd(1, 1, 12.0) == Verdict::kAccepted);
  CHECK(r.core.ready(r.now));
  CHECK(r.act(1) == 12.0);
  CHECK(r.core.counters(1).safe_transitions == 0);
  // Dead for real: the lockstep deadline takes it, 0.5 s after the tick's sample.
  r.now += kTsNs;
  r.encoder(2);
  CHECK(r.core.check_deadlines(r.now + 500'000'001) == 1);
  CHECK(r.core.safe_cause(1) == gateway::SafeCause::kDeadline);
  // The same loss in wall mode is SAFE at once.
  Rig w;
  w.encoder(0);
  REQUIRE(w.cmd(1, 0, 10.0) == Verdict::kAccepted);
  CHECK(w.core.on_liveliness_lost(7) == 1);
  CHECK(w.core.mode(1) == FingerMode::kSafe);
  CHECK(w.core.safe_cause(1) == gateway::SafeCause::kLiveliness);
}

TEST_CASE("start-up grace - a finger without a controller goes SAFE after the grace") {
  GatewayConfig c = lockstep_cfg();
  c.startup_grace_s = 1.0;
  c.active = {false, true, false, false, false, false};
  Rig r(c);
  r.encoder(0);
  CHECK_FALSE(r.core.ready(r.now + 500'000'000));
  CHECK(r.core.check_deadlines(r.now + 1'000'000'001) == 1);
  CHECK(r.core.mode(1) == FingerMode::kSafe);
  // SAFE fingers wait one deadline per tick, then never block the plant.
  CHECK_FALSE(r.core.ready(r.now + kTsNs));
  CHECK(r.core.ready(r.now + 2 * kTsNs));
}

TEST_CASE("recovery needs recover_count valid commands for consecutive ticks (hysteresis)") {
  GatewayConfig c;
  c.recover_count = 3;
  Rig r(c);
  r.encoder(0);
  REQUIRE(r.cmd(1, 0, 10.0) == Verdict::kAccepted);
  CHECK(r.core.on_liveliness_lost(7) == 1);  // the writer of controller 7 owns index
  CHECK(r.core.mode(1) == FingerMode::kSafe);
  CHECK(r.core.safe_cause(1) == gateway::SafeCause::kLiveliness);
  std::uint64_t k = 0;
  auto next_tick = [&] {
    r.now += kTsNs;
    r.encoder(++k);
  };
  next_tick();
  CHECK(r.cmd(1, k, 10.0) == Verdict::kAcceptedSafe);
  next_tick();
  CHECK(r.cmd(1, k, 10.0) == Verdict::kAcceptedSafe);
  next_tick();
  CHECK(r.cmd(1, k, std::nan("")) == Verdict::kNotFinite);  // breaks the streak
  CHECK(r.act(1) == 0.0);
  for (int i = 0; i < 2; ++i) {
    next_tick();
    CHECK(r.cmd(1, k, 10.0) == Verdict::kAcceptedSafe);
    CHECK(r.act(1) == 0.0);
  }
  next_tick();
  CHECK(r.cmd(1, k, 10.0) == Verdict::kAccepted);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  CHECK(r.act(1) == 10.0);
  CHECK(r.core.counters(1).liveliness_losses == 1);
}

TEST_CASE("a restarted controller (new id - seq from 1) takes over a SAFE finger") {
  GatewayConfig c;
  c.recover_count = 2;
  Rig r(c);
  r.encoder(0);
  REQUIRE(r.cmd_seq(2, 0, 5.0, 500, 1) == Verdict::kAccepted);
  r.now += kTsNs;
  r.encoder(1);
  CHECK(r.core.check_deadlines(r.now + 3 * kTsNs) == 1);
  r.now += 3 * kTsNs;
  r.encoder(3);
  CHECK(r.cmd_seq(2, 3, 5.0, 1, 2) == Verdict::kAcceptedSafe);
  r.now += kTsNs;
  r.encoder(4);
  CHECK(r.cmd_seq(2, 4, 5.0, 2, 2) == Verdict::kAccepted);
  // The old controller is no longer the owner.
  r.now += kTsNs;
  r.encoder(5);
  CHECK(r.cmd_seq(2, 5, 5.0, 501, 1) == Verdict::kWrongOwner);
}

TEST_CASE("the same controller restarted (same id, seq from 1) takes its SAFE finger back") {
  GatewayConfig c;
  c.recover_count = 2;
  Rig r(c);
  r.encoder(0);
  REQUIRE(r.cmd_seq(2, 0, 5.0, 500, 1) == Verdict::kAccepted);
  // While ACTIVE a sequence that starts again is out of sequence (a replay, not a restart).
  r.now += kTsNs;
  r.encoder(1);
  CHECK(r.cmd_seq(2, 1, 5.0, 1, 1) == Verdict::kOutOfSequence);
  CHECK(r.core.check_deadlines(r.now + 3 * kTsNs) == 1);  // then the controller dies: SAFE
  r.now += 3 * kTsNs;
  r.encoder(4);
  CHECK(r.cmd_seq(2, 4, 5.0, 1, 1) == Verdict::kAcceptedSafe);  // the new process, seq 1
  r.now += kTsNs;
  r.encoder(5);
  CHECK(r.cmd_seq(2, 5, 5.0, 2, 1) == Verdict::kAccepted);
  CHECK(r.core.mode(2) == FingerMode::kActive);
  r.now += kTsNs;
  r.encoder(6);
  CHECK(r.cmd_seq(2, 6, 5.0, 2, 1) == Verdict::kOutOfSequence);  // ACTIVE again: rising only
}

TEST_CASE("emergency stop latches every finger SAFE until released and recovered") {
  GatewayConfig c;
  c.recover_count = 2;
  Rig r(c);
  r.encoder(0);
  for (std::uint8_t f = 0; f < 6; ++f) REQUIRE(r.cmd(f, 0, 10.0) == Verdict::kAccepted);
  r.core.on_estop(true);
  for (std::size_t f = 0; f < 6; ++f) {
    CHECK(r.core.mode(f) == FingerMode::kSafe);
    CHECK(r.act(f) == 0.0);
  }
  std::uint64_t k = 0;
  for (int i = 0; i < 5; ++i) {  // commands keep coming: still SAFE while engaged
    r.now += kTsNs;
    r.encoder(++k);
    CHECK(r.cmd(1, k, 10.0) == Verdict::kAcceptedSafe);
  }
  r.core.on_estop(false);
  r.now += kTsNs;
  r.encoder(++k);
  CHECK(r.cmd(1, k, 10.0) == Verdict::kAcceptedSafe);
  r.now += kTsNs;
  r.encoder(++k);
  CHECK(r.cmd(1, k, 10.0) == Verdict::kAccepted);
  CHECK(r.act(1) == 10.0);
}

TEST_CASE("duty is clamped and rate-limited (sequence computed by hand)") {
  GatewayConfig c;
  c.duty_limit_pct = 50.0;
  c.rate_limit_pct_per_tick = 30.0;
  Rig r(c);
  r.encoder(0, {0, 10, 0, 0, 0, 0});  // index at 14.4 deg: inside the joint range
  std::uint64_t k = 0;
  const double want[] = {30.0, 50.0, 50.0, 20.0};  // 80 -> clamp 50, rate from 0: 30, 50...
  const double asked[] = {80.0, 80.0, 45.0 + 5.0, -10.0};
  for (int i = 0; i < 4; ++i) {
    if (i > 0) {
      r.now += kTsNs;
      r.encoder(++k, {0, 10, 0, 0, 0, 0});
    }
    CHECK(r.cmd(1, k, asked[i]) == Verdict::kAccepted);
    CHECK(r.act(1) == Approx(want[i]));
  }
  CHECK(r.core.counters(1).clamped == 2);
  CHECK(r.core.counters(1).rate_limited == 2);  // 0 -> 30 and 50 -> 20
}

TEST_CASE("joint guard - no duty pushing further into a joint limit") {
  Rig r;  // index limits 0..110
  const std::int32_t at_max = static_cast<std::int32_t>(std::ceil(110.0 / 1.44));
  r.encoder(0, {0, at_max, 0, 0, 0, 0});
  CHECK(r.cmd(1, 0, 40.0) == Verdict::kAccepted);
  CHECK(r.act(1) == 0.0);
  r.now += kTsNs;
  r.encoder(1, {0, at_max, 0, 0, 0, 0});
  CHECK(r.cmd(1, 1, -40.0) == Verdict::kAccepted);  // back out of the limit: allowed
  CHECK(r.act(1) == -40.0);
  r.now += kTsNs;
  r.encoder(2, {0, 0, 0, 0, 0, 0});  // at the lower stop: no negative duty
  CHECK(r.cmd(1, 2, -30.0) == Verdict::kAccepted);
  CHECK(r.act(1) == 0.0);
  CHECK(r.core.counters(1).joint_guarded == 2);
}

TEST_CASE("bad gateway settings are refused naming the field") {
  GatewayConfig c;
  c.ts_s = 0.0;
  CHECK_THROWS_WITH(GatewayCore(c), Catch::Contains("'ts'") && Catch::Contains("allowed"));
  c = GatewayConfig{};
  c.recover_count = 0;
  CHECK_THROWS_WITH(GatewayCore(c), Catch::Contains("recover_count"));
  c = GatewayConfig{};
  c.min_deg[4] = 200;
  CHECK_THROWS_WITH(GatewayCore(c), Catch::Contains("calibration.little"));
  CHECK_THROWS_AS(gateway::parse_clock_mode("fast"), ConfigError);
}
