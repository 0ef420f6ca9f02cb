// The gateway's three pure parts, table-driven: CommandValidator, OwnershipTracker,
// FingerFsm. Each row is a case computed by hand from docs/gateway.md's rules. Then the
// safety-path defects of issue 11, each through GatewayCore, each failing before its fix.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/gateway/command_validator.hpp"
#include "digitus/gateway/finger_fsm.hpp"
#include "digitus/gateway/gateway_core.hpp"
#include "digitus/gateway/ownership_tracker.hpp"

using namespace digitus;
using gateway::ClockMode;
using gateway::FingerMode;
using gateway::SafeCause;
using gateway::Verdict;

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTsNs = 10'000'000;

bus::MotorCommand command(std::uint8_t finger, std::uint64_t tick, double duty,
                          std::uint64_t seq = 1, std::uint32_t id = 7) {
  bus::MotorCommand c;
  c.finger = finger;
  c.tick = tick;
  c.duty_pct = duty;
  c.seq = seq;
  c.controller_id = id;
  return c;
}
}  // namespace

TEST_CASE("CommandValidator - table of content checks against the plant tick") {
  struct Row {
    ClockMode mode;
    std::uint8_t finger;
    bool has_tick;
    std::uint64_t plant_tick;
    std::uint64_t tick;
    double duty;
    Verdict want;
  };
  const ClockMode W = ClockMode::kWall, L = ClockMode::kLockstep;
  const std::vector<Row> rows = {
      {W, 1, true, 10, 10, 20.0, Verdict::kAccepted},
      {W, 1, true, 10, 9, 20.0, Verdict::kAccepted},  // k-1: the plant still holds it
      {L, 1, true, 10, 9, 20.0, Verdict::kStale},     // lockstep: k only
      {L, 1, true, 10, 10, 20.0, Verdict::kAccepted},
      {W, 1, true, 10, 8, 20.0, Verdict::kStale},
      {W, 1, true, 0, 0, 20.0, Verdict::kAccepted},  // k = 0 has no k-1
      {W, 1, true, 10, 11, 20.0, Verdict::kFuture},
      {W, 1, true, 10, 10, kNan, Verdict::kNotFinite},
      {W, 1, true, 10, 10, -kInf, Verdict::kNotFinite},
      {W, 1, true, 10, 10, 100.0, Verdict::kAccepted},  // the bound itself
      {W, 1, true, 10, 10, -100.0, Verdict::kAccepted},
      {W, 1, true, 10, 10, 100.0001, Verdict::kOutOfRange},
      {W, 1, true, 10, 10, -1e300, Verdict::kOutOfRange},
      {W, 1, false, 0, 0, 20.0, Verdict::kNoState},
      {W, 1, false, 0, 0, kNan, Verdict::kNoState},  // no state comes first
      {W, 0, true, 10, 10, 20.0, Verdict::kUnknownFinger},  // inactive here
      {W, 6, true, 10, 10, 20.0, Verdict::kUnknownFinger},
      {W, 255, true, 10, 10, kNan, Verdict::kUnknownFinger},
      {W, 1, true, 10, 11, kNan, Verdict::kNotFinite},  // content before tick
  };
  const std::array<bool, 6> active{false, true, true, true, true, true};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    INFO("row " << i);
    const gateway::CommandValidator v(r.mode, active);
    CHECK(v.check(command(r.finger, r.tick, r.duty), r.has_tick, r.plant_tick) == r.want);
  }
}

TEST_CASE("OwnershipTracker - table of owner, sequence and tick decisions") {
  struct Step {
    std::uint32_t id;
    std::uint64_t seq;
    std::uint64_t tick;
    bool owner_live;
    Verdict want;
    std::uint32_t owner_after;
  };
  struct Case {
    const char* name;
    std::vector<Step> steps;
  };
  const Verdict A = Verdict::kAccepted;
  const std::vector<Case> cases = {
      {"first writer owns; seq and tick rise",
       {{7, 1, 0, false, A, 7}, {7, 2, 1, true, A, 7}, {7, 3, 2, true, A, 7}}},
      {"a copy of an admitted command is a stale duplicate, live or not",
       {{7, 1, 0, false, A, 7}, {7, 1, 0, true, Verdict::kOutOfSequence, 7},
        {7, 1, 0, false, Verdict::kStale, 7}}},
      {"seq must rise while live",
       {{7, 5, 0, false, A, 7}, {7, 5, 1, true, Verdict::kOutOfSequence, 7},
        {7, 4, 1, true, Verdict::kOutOfSequence, 7}, {7, 6, 1, true, A, 7}}},
      {"tick must rise even with a rising seq",
       {{7, 1, 3, false, A, 7}, {7, 2, 3, true, Verdict::kStale, 7},
        {7, 3, 2, true, Verdict::kStale, 7}, {7, 4, 4, true, A, 7}}},
      {"another id while the owner is live is refused",
       {{7, 1, 0, false, A, 7}, {9, 1, 1, true, Verdict::kWrongOwner, 7}}},
      {"another id takes over when the owner is not live",
       {{7, 100, 0, false, A, 7}, {9, 1, 1, false, A, 9},
        {7, 101, 2, true, Verdict::kWrongOwner, 9}}},
      {"the same id restarted (seq from 1) takes back a not-live finger, on a new tick only",
       {{7, 100, 5, false, A, 7}, {7, 1, 5, false, Verdict::kStale, 7},
        {7, 2, 6, false, A, 7}, {7, 3, 7, true, A, 7}}},
      {"a takeover cannot reuse the old owner's tick",
       {{7, 1, 4, false, A, 7}, {9, 1, 4, false, Verdict::kStale, 7}, {9, 2, 5, false, A, 9}}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    gateway::OwnershipTracker t;
    for (std::size_t i = 0; i < c.steps.size(); ++i) {
      const Step& s = c.steps[i];
      INFO("step " << i);
      CHECK(t.admit(command(1, s.tick, 1.0, s.seq, s.id), 1000 + s.id, s.owner_live) == s.want);
      CHECK(t.owner() == s.owner_after);
      CHECK(t.owner_writer() == 1000 + s.owner_after);
    }
  }
}

TEST_CASE("OwnershipTracker - a new plant epoch restarts the tick count, not the owner") {
  gateway::OwnershipTracker t;
  REQUIRE(t.admit(command(1, 500, 1.0, 1), 1, true) == Verdict::kAccepted);
  CHECK(t.admit(command(1, 0, 1.0, 2), 1, true) == Verdict::kStale);
  t.new_epoch();
  CHECK(t.admit(command(1, 0, 1.0, 3), 1, true) == Verdict::kAccepted);
  CHECK(t.admit(command(1, 0, 1.0, 4), 1, true) == Verdict::kStale);
  CHECK(t.admit(command(1, 1, 1.0, 4, 9), 2, true) == Verdict::kWrongOwner);
}

TEST_CASE("FingerFsm - table of event sequences and the modes they lead to") {
  enum Ev { kCmd, kReject, kDeadline, kLive, kEstopOn, kEstopOff, kEpoch, kStartupGrace };
  struct Step {
    Ev ev;
    std::uint64_t tick;  // kCmd: the admitted command's tick
    FingerMode want;
  };
  struct Case {
    const char* name;
    int recover;
    std::vector<Step> steps;
  };
  const FingerMode O = FingerMode::kOff, A = FingerMode::kActive, S = FingerMode::kSafe;
  const std::vector<Case> cases = {
      {"OFF -> ACTIVE on the first command", 3, {{kCmd, 0, A}, {kCmd, 1, A}}},
      {"faults take ACTIVE to SAFE; OFF stays OFF", 3,
       {{kDeadline, 0, O}, {kLive, 0, O}, {kCmd, 0, A}, {kDeadline, 0, S}}},
      {"recovery over 3 consecutive ticks", 3,
       {{kCmd, 0, A}, {kLive, 0, S}, {kCmd, 1, S}, {kCmd, 2, S}, {kCmd, 3, A}}},
      {"a gap in the ticks starts the count again", 3,
       {{kCmd, 0, A}, {kDeadline, 0, S}, {kCmd, 1, S}, {kCmd, 2, S}, {kCmd, 4, S}, {kCmd, 5, S},
        {kCmd, 6, A}}},
      {"a rejection starts the count again", 3,
       {{kCmd, 0, A}, {kDeadline, 0, S}, {kCmd, 1, S}, {kCmd, 2, S}, {kReject, 0, S},
        {kCmd, 3, S}, {kCmd, 4, S}, {kCmd, 5, A}}},
      {"e-stop latches: no command counts while engaged", 2,
       {{kCmd, 0, A}, {kEstopOn, 0, S}, {kCmd, 1, S}, {kCmd, 2, S}, {kCmd, 3, S},
        {kEstopOff, 0, S}, {kCmd, 4, S}, {kCmd, 5, A}}},
      {"a finger first commanded under e-stop starts SAFE", 1,
       {{kEstopOn, 0, O}, {kCmd, 0, S}, {kCmd, 1, S}, {kEstopOff, 0, S}, {kCmd, 2, A}}},
      {"a new epoch breaks a streak", 3,
       {{kCmd, 0, A}, {kDeadline, 0, S}, {kCmd, 7, S}, {kCmd, 8, S}, {kEpoch, 0, S},
        {kCmd, 0, S}, {kCmd, 1, S}, {kCmd, 2, A}}},
      {"recover_count 1: the first fresh command recovers", 1,
       {{kCmd, 0, A}, {kLive, 0, S}, {kCmd, 9, A}}},
      {"no controller within the start-up grace: OFF -> SAFE", 2,
       {{kStartupGrace, 0, S}, {kCmd, 3, S}, {kCmd, 4, A}}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    gateway::FingerFsm fsm(c.recover);
    for (std::size_t i = 0; i < c.steps.size(); ++i) {
      const Step& s = c.steps[i];
      INFO("step " << i);
      switch (s.ev) {
        case kCmd: {
          const Verdict v = fsm.on_admitted(s.tick);
          CHECK(v == (s.want == A ? Verdict::kAccepted : Verdict::kAcceptedSafe));
          break;
        }
        case kReject:
          fsm.on_rejected();
          break;
        case kDeadline:
          (void)fsm.on_fault(SafeCause::kDeadline);
          break;
        case kLive:
          (void)fsm.on_fault(SafeCause::kLiveliness);
          break;
        case kEstopOn:
          fsm.on_estop(true);
          break;
        case kEstopOff:
          fsm.on_estop(false);
          break;
        case kEpoch:
          fsm.new_epoch();
          break;
        case kStartupGrace:
          (void)fsm.on_fault(SafeCause::kDeadline, true);
          break;
      }
      CHECK(fsm.mode() == s.want);
    }
  }
}

TEST_CASE("FingerFsm - counts transitions and recoveries, keeps the cause") {
  gateway::FingerFsm fsm(1);
  (void)fsm.on_admitted(0);
  CHECK(fsm.on_fault(SafeCause::kDeadline));
  CHECK_FALSE(fsm.on_fault(SafeCause::kLiveliness));  // already SAFE: no second transition
  CHECK(fsm.cause() == SafeCause::kDeadline);
  CHECK(fsm.on_admitted(1) == Verdict::kAccepted);
  CHECK(fsm.cause() == SafeCause::kNone);
  fsm.on_estop(true);
  CHECK(fsm.cause() == SafeCause::kEmergencyStop);
  CHECK(fsm.safe_transitions() == 2);
  CHECK(fsm.recoveries() == 1);
}

// ---- the defects, through GatewayCore --------------------------------------------------

namespace {
struct Core {
  explicit Core(gateway::GatewayConfig c = {}) : core(c) {}
  gateway::GatewayCore core;
  std::array<bus::FingerState, 6> states{};
  std::uint64_t now = 1'000'000'000;
  void encoder(std::uint64_t tick, std::uint32_t epoch = 1,
               std::array<std::int32_t, 6> counts = {}) {
    bus::EncoderSample e;
    e.tick = tick;
    e.epoch = epoch;
    e.counts = counts;
    REQUIRE(core.on_encoder(e, now, states));
  }
  Verdict cmd(std::uint8_t f, std::uint64_t tick, double duty, std::uint64_t seq,
              std::uint32_t id = 7, std::uint64_t writer = 70) {
    return core.on_command(command(f, tick, duty, seq, id), now, writer);
  }
  double act(std::size_t f) const {
    bus::Actuation a;
    core.actuation(a);
    return a.duty_pct[f];
  }
};
}  // namespace

TEST_CASE("defect - copies of one command while SAFE do not bring the finger back") {
  gateway::GatewayConfig c;
  c.recover_count = 5;
  Core r(c);
  r.encoder(0);
  REQUIRE(r.cmd(1, 0, 10.0, 10) == Verdict::kAccepted);
  r.now += kTsNs;
  r.encoder(1);
  REQUIRE(r.core.check_deadlines(r.now + 3 * kTsNs) == 1);
  r.now += 3 * kTsNs;
  r.encoder(4);
  // Five copies of one message (seq <= last_seq, as a restarted controller's would be), all
  // in one tick: one is admitted, four are duplicates; the finger stays SAFE.
  CHECK(r.cmd(1, 4, 10.0, 3) == Verdict::kAcceptedSafe);
  for (int i = 0; i < 4; ++i) CHECK(r.cmd(1, 4, 10.0, 3) == Verdict::kStale);
  CHECK(r.core.mode(1) == FingerMode::kSafe);
  CHECK(r.act(1) == 0.0);
  // Five fresh, consecutive ticks do (the duplicates broke the first streak).
  for (std::uint64_t k = 5; k <= 9; ++k) {
    r.now += kTsNs;
    r.encoder(k);
    CHECK(r.cmd(1, k, 10.0, k) == (k < 9 ? Verdict::kAcceptedSafe : Verdict::kAccepted));
  }
  CHECK(r.core.mode(1) == FingerMode::kActive);
}

TEST_CASE("defect - a restarted plant (new epoch, ticks from 0) is followed, not ignored") {
  Core r;
  for (std::uint64_t k = 0; k <= 300; ++k) {
    r.encoder(k, 41);
    REQUIRE(r.cmd(1, k, 10.0, k + 1) == Verdict::kAccepted);
    r.now += kTsNs;
  }
  // The plant restarts: a new session id, tick 0 again.
  r.encoder(0, 42);
  CHECK(r.core.tick() == 0);
  CHECK(r.core.epoch() == 42);
  CHECK(r.core.epoch_changes() == 1);
  CHECK(r.states[1].tick == 0);
  CHECK(r.states[1].epoch == 42);
  CHECK(r.cmd(1, 0, 12.0, 400) == Verdict::kAccepted);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  bus::Actuation a;
  r.core.actuation(a);
  CHECK(a.epoch == 42);
  CHECK(a.tick == 0);
  // A sample of the same session older than the current tick is still ignored.
  r.now += kTsNs;
  r.encoder(1, 42);
  bus::EncoderSample old;
  old.tick = 0;
  old.epoch = 42;
  CHECK_FALSE(r.core.on_encoder(old, r.now, r.states));
}

TEST_CASE("defect - velocity spans the ticks between samples: a skipped sample does not double it") {
  Core r;
  r.encoder(0, 1, {0, 0, 0, 0, 0, 0});
  CHECK(r.states[1].velocity_deg_s == 0.0);
  r.now += kTsNs;
  r.encoder(1, 1, {0, 10, 0, 0, 0, 0});  // 14.4 deg in one tick: 1440 deg/s
  CHECK(r.states[1].velocity_deg_s == Approx(1440.0));
  r.now += 2 * kTsNs;
  r.encoder(3, 1, {0, 30, 0, 0, 0, 0});  // tick 2 never came: 28.8 deg over 2 ticks
  CHECK(r.states[1].velocity_deg_s == Approx(1440.0));
  r.encoder(3, 1, {0, 30, 0, 0, 0, 0});  // the same tick again: the same velocity
  CHECK(r.states[1].velocity_deg_s == Approx(1440.0));
  r.now += kTsNs;
  r.encoder(0, 2, {0, 40, 0, 0, 0, 0});  // a new session: no velocity across it
  CHECK(r.states[1].velocity_deg_s == 0.0);
}

TEST_CASE("defect - a negative or zero deg_per_count is refused (the joint guard needs +)") {
  for (const double d : {-1.44, 0.0, kNan, 400.0}) {
    INFO(d);
    gateway::GatewayConfig c;
    c.deg_per_count[2] = d;
    CHECK_THROWS_WITH(gateway::GatewayCore(c), Catch::Contains("calibration.middle.deg_per_count") &&
                                                   Catch::Contains("positive duty"));
  }
}

TEST_CASE("defect - liveliness loss is attributed to the writer, not guessed from silence") {
  Core r;
  r.encoder(0);
  REQUIRE(r.cmd(1, 0, 10.0, 1, 7, 70) == Verdict::kAccepted);  // index: writer 70
  REQUIRE(r.cmd(2, 0, 10.0, 1, 8, 80) == Verdict::kAccepted);  // middle: writer 80
  r.now += kTsNs;
  r.encoder(1);
  REQUIRE(r.cmd(2, 1, 10.0, 2, 8, 80) == Verdict::kAccepted);
  // Index owes tick 1 (silent) but its writer is alive; middle's writer is lost.
  CHECK(r.core.on_liveliness_lost(80) == 1);
  CHECK(r.core.mode(2) == FingerMode::kSafe);
  CHECK(r.core.safe_cause(2) == SafeCause::kLiveliness);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  // A writer that owns nothing, and an unknown writer, change nothing.
  CHECK(r.core.on_liveliness_lost(99) == 0);
  CHECK(r.core.on_liveliness_lost(0) == 0);
  CHECK(r.core.mode(1) == FingerMode::kActive);
  // One controller process commanding two fingers with one writer: both go.
  Core two;
  two.encoder(0);
  REQUIRE(two.cmd(3, 0, 5.0, 1, 9, 90) == Verdict::kAccepted);
  REQUIRE(two.cmd(4, 0, 5.0, 2, 9, 90) == Verdict::kAccepted);
  CHECK(two.core.on_liveliness_lost(90) == 2);
  CHECK(two.core.mode(3) == FingerMode::kSafe);
  CHECK(two.core.mode(4) == FingerMode::kSafe);
}

TEST_CASE("every verdict is counted per finger") {
  Core r;
  r.encoder(10);
  CHECK(r.cmd(1, 10, 20.0, 1) == Verdict::kAccepted);
  CHECK(r.cmd(1, 10, kNan, 2) == Verdict::kNotFinite);
  CHECK(r.cmd(1, 10, 20.0, 3) == Verdict::kStale);
  CHECK(r.cmd(1, 12, 20.0, 4) == Verdict::kFuture);
  const auto& v = r.core.counters(1).verdicts;
  CHECK(v[static_cast<std::size_t>(Verdict::kAccepted)] == 1);
  CHECK(v[static_cast<std::size_t>(Verdict::kNotFinite)] == 1);
  CHECK(v[static_cast<std::size_t>(Verdict::kStale)] == 1);
  CHECK(v[static_cast<std::size_t>(Verdict::kFuture)] == 1);
  CHECK(v[static_cast<std::size_t>(Verdict::kOutOfRange)] == 0);
}
