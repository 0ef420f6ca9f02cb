// GatewayNode over the in-process fake bus: encoder -> FingerState, commands -> Actuation,
// rogue commands never appear in any Actuation, e-stop topic, config file errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>

#include "fake_bus.hpp"
#include "log_capture.hpp"
#include "digitus/common/error.hpp"
#include "digitus/gateway/gateway_node.hpp"

using namespace digitus;

namespace {
bus::Participant fake(int domain) { return test::fake_bus(domain); }
bus::ReaderOptions<bus::Actuation> all_actuations() {
  bus::ReaderOptions<bus::Actuation> o;
  o.queue_depth = 1024;
  return o;
}
// A wall-mode gateway over the fake bus, stepped as run() steps it at 100 Hz.
struct WallRig {
  WallRig(int domain, std::array<bool, 6> active)
      : p(fake(domain)), node(p, config(active), quiet()), enc(p), cmd(p) {}
  static gateway::GatewayConfig config(std::array<bool, 6> active) {
    gateway::GatewayConfig c;
    c.active = active;
    return c;
  }
  static gateway::GatewayNodeOptions quiet() {
    gateway::GatewayNodeOptions o;
    o.verbose = false;
    return o;
  }
  void encoder(std::uint64_t k) {
    bus::EncoderSample e;
    e.tick = k;
    REQUIRE(enc.write(e) == bus::WriteStatus::kOk);
  }
  void command(std::uint8_t finger, std::uint64_t k, std::uint64_t seq) {
    bus::MotorCommand c;
    c.tick = k;
    c.duty_pct = 10.0;
    c.finger = finger;
    c.seq = seq;
    REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
  }
  /// The step that takes the commands (100 us after the tick's), then the checks every Ts/4.
  void rest_of_tick(std::uint64_t tick_ns) {
    node.spin_once(tick_ns + 100'000);
    for (int q = 1; q < 4; ++q) node.spin_once(tick_ns + q * 2'500'000);
  }
  bus::Participant p;
  gateway::GatewayNode node;
  bus::Writer<bus::EncoderSample> enc;
  bus::Writer<bus::MotorCommand> cmd;
};
bus::ReaderOptions<bus::FingerState> all_states() {
  bus::ReaderOptions<bus::FingerState> o;
  o.queue_depth = 1024;
  return o;
}
}  // namespace

TEST_CASE("gateway node - states out - validated actuation out - rogue values never forwarded") {
  bus::Participant p = fake(201);
  gateway::GatewayConfig cfg;
  cfg.mode = gateway::ClockMode::kLockstep;
  cfg.active = {false, true, false, false, false, false};
  gateway::GatewayNodeOptions opt;
  opt.verbose = false;
  gateway::GatewayNode node(p, cfg, opt);
  bus::Writer<bus::EncoderSample> enc(p);
  bus::Writer<bus::MotorCommand> cmd(p);
  bus::Writer<bus::EmergencyStop> estop(p);
  bus::Reader<bus::Actuation> act(p, all_actuations());
  bus::Reader<bus::FingerState> states(p, all_states());

  std::uint64_t now = 5'000'000'000;
  std::uint64_t seq = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::uint64_t k = 0; k < 20; ++k) {
    bus::EncoderSample e;
    e.tick = k;
    e.counts[1] = static_cast<std::int32_t>(k + 1);
    REQUIRE(enc.write(e) == bus::WriteStatus::kOk);
    node.spin_once(now);
    bus::FingerState s;
    REQUIRE(states.take(s));
    CHECK(s.finger == 1);
    CHECK(s.tick == k);
    CHECK(s.position_deg == Approx((k + 1) * 1.44));
    CHECK_FALSE(states.take(s));  // only the active finger
    // Rogue commands first (NaN, out of range, future, stale), then the real one.
    bus::MotorCommand c;
    c.finger = 1;
    c.controller_id = 3;
    c.tick = k;
    c.duty_pct = nan;
    c.seq = ++seq;
    REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
    c.duty_pct = 900.0;
    c.seq = ++seq;
    REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
    c.duty_pct = 77.0;
    c.tick = k + 3;
    c.seq = ++seq;
    REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
    if (k > 0) {
      c.tick = k - 1;
      c.seq = ++seq;
      REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
    }
    node.spin_once(now + 1000);
    bus::Actuation none;
    CHECK_FALSE(act.take(none));  // lockstep: nothing before the finger's command for k
    c.tick = k;
    c.duty_pct = 5.0;
    c.seq = ++seq;
    REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
    node.spin_once(now + 2000);
    bus::Actuation a;
    REQUIRE(act.take(a));
    CHECK(a.tick == k);
    CHECK(a.duty_pct[1] == 5.0);
    CHECK_FALSE(act.take(a));  // exactly one per tick in lockstep
    now += 10'000'000;
  }
  const auto& n = node.core().counters(1);
  CHECK(n.accepted == 20);
  CHECK(n.invalid == 60);  // NaN, range, future per tick
  CHECK(n.stale == 19);

  // Emergency stop over the topic: next actuation carries zero and the safe flag.
  bus::EmergencyStop es;
  es.engaged = true;
  REQUIRE(estop.write(es) == bus::WriteStatus::kOk);
  bus::EncoderSample e;
  e.tick = 20;
  REQUIRE(enc.write(e) == bus::WriteStatus::kOk);
  bus::MotorCommand c;
  c.finger = 1;
  c.controller_id = 3;
  c.tick = 20;
  c.duty_pct = 5.0;
  c.seq = ++seq;
  REQUIRE(cmd.write(c) == bus::WriteStatus::kOk);
  node.spin_once(now);
  bus::Actuation a;
  REQUIRE(act.take(a));
  CHECK(a.duty_pct[1] == 0.0);
  CHECK((a.flags & bus::Actuation::kFlagSafeState) != 0);
  CHECK(node.core().mode(1) == gateway::FingerMode::kSafe);
}

TEST_CASE("gateway node - wall mode - a silent controller is SAFE at the first check past 2 Ts") {
  WallRig r(202, {true, true, false, false, false, false});
  gateway::GatewayNode& node = r.node;
  bus::Reader<bus::Actuation> act(r.p, all_actuations());
  bus::ReaderOptions<bus::GatewayStatus> so;
  so.queue_depth = 1024;
  bus::Reader<bus::GatewayStatus> status(r.p, so);
  std::uint64_t now = 1'000'000'000;
  std::uint64_t seq = 0;
  std::uint64_t last_thumb_ns = 0;
  for (std::uint64_t k = 0; k < 10; ++k) {
    r.encoder(k);
    node.spin_once(now);
    r.command(1, k, ++seq);  // index: every tick
    if (k < 4) {             // thumb's controller dies after tick 3
      r.command(0, k, seq);
      last_thumb_ns = now;
    }
    r.rest_of_tick(now);  // checks every Ts/4 between ticks, as run() does
    now += 10'000'000;
  }
  bus::Actuation a;
  std::uint64_t first_zero_ns = 0;
  bool thumb_safe = false;
  while (act.take(a)) {
    CHECK(a.duty_pct[1] == 10.0);  // index unaffected
    if (!thumb_safe && a.duty_pct[0] == 0.0 && a.tick >= 4) {
      thumb_safe = true;
      first_zero_ns = a.stamp_ns;
    }
  }
  REQUIRE(thumb_safe);
  // Tick 4 (last + Ts) is the first one thumb does not answer; its deadline is 2 Ts after
  // that sample; SAFE at the first check after it (checks every Ts/4).
  const std::uint64_t due = last_thumb_ns + 10'000'000 + 20'000'000;
  CHECK(first_zero_ns > due);
  CHECK(first_zero_ns <= due + 2'500'000);
  CHECK(node.core().counters(0).deadline_misses == 1);
  CHECK(node.core().mode(1) == gateway::FingerMode::kActive);
  // GatewayStatus goes out at once on the mode change, not at the next 0.1 s period (the
  // run is 0.1 s long: the periodic one went out at the first step only).
  bus::GatewayStatus g;
  std::uint64_t first_safe_status_ns = 0;
  while (status.take(g))
    if (first_safe_status_ns == 0 && g.mode[0] == 2) {
      first_safe_status_ns = g.stamp_ns;
      CHECK(g.safe_transitions[0] == 1);
    }
  CHECK(first_safe_status_ns == first_zero_ns);
}

TEST_CASE("gateway node - wall mode - a step that comes 4 Ts late is no deadline miss") {
  // The node steps every Ts/4, then not for 40 ms after tick 5's sample (a machine stall:
  // the controller's command for tick 5 comes with the next step). Without the blind-time
  // rule (GatewayCore::watching) tick 5 would be 4 Ts old: SAFE.
  WallRig r(203, {false, true, false, false, false, false});
  std::uint64_t now = 1'000'000'000;
  for (std::uint64_t k = 0; k < 10; ++k) {
    r.encoder(k);
    r.node.spin_once(now);
    if (k == 5) now += 40'000'000;  // the stall: no step, no command
    r.command(1, k, k + 1);
    r.rest_of_tick(now);
    now += 10'000'000;
  }
  const gateway::GatewayCore& core = r.node.core();
  CHECK(core.counters(1).deadline_misses == 0);
  CHECK(core.counters(1).safe_transitions == 0);
  CHECK(core.mode(1) == gateway::FingerMode::kActive);
  CHECK(core.blind_gaps() == 1);
  CHECK(core.blind_ns() == 40'100'000 - 5'000'000);  // the gap less Ts/2
  CHECK(core.longest_gap_ns() == 40'100'000);
}

TEST_CASE("gateway node - wall mode - a late command and an uncommanded tick are incidents") {
  // The gateway's side of a deadline miss goes to its flight recorder, so its dump joins the
  // late node's: tick 4 never commanded, tick 7's command after tick 8's sample.
  for (const bool miss : {false, true}) {
    WallRig r(miss ? 205 : 204, {false, true, false, false, false, false});
    std::uint64_t now = 1'000'000'000;
    std::uint64_t seq = 0;
    for (std::uint64_t k = 0; k < 12; ++k) {
      r.encoder(k);
      r.node.spin_once(now);
      if (miss && k == 8) r.command(1, 7, ++seq);  // tick 7's, after tick 8's sample
      if (!miss || (k != 4 && k != 7)) r.command(1, k, ++seq);
      r.rest_of_tick(now);
      now += 10'000'000;
    }
    INFO("miss " << miss);
    CHECK(r.node.core().counters(1).accepted == (miss ? 11u : 12u));
    CHECK(r.node.core().mode(1) == gateway::FingerMode::kActive);  // 1 Ts late: no SAFE
    CHECK(r.node.recorder().armed() == miss);
    test::LogCapture cap;
    r.node.recorder().flush(&cap.sink);
    const auto lines = cap.lines();
    REQUIRE(lines.size() == (miss ? 1u : 0u));
    if (!miss) continue;
    const std::string& d = lines[0];
    CHECK(d.find("\"incident\":{\"tick\":4,\"last_tick\":7,") != std::string::npos);
    CHECK(d.find("{\"cause\":\"no command index x1\",\"count\":1}") != std::string::npos);
    CHECK(d.find("{\"cause\":\"late index\",\"count\":1}") != std::string::npos);
  }
}

TEST_CASE("gateway config file - values applied - errors name file - line and key") {
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_gateway_cfg.yaml";
  {
    std::ofstream f(path);
    f << "mode: lockstep\nts: 0.001\nfingers: [index, ring]\nrecover_count: 7\n"
         "calibration:\n  ring: {deg_per_count: 0.5, max_deg: 80}\n";
  }
  gateway::GatewayConfig c;
  gateway::GatewayNodeOptions o;
  gateway::load_gateway_config(path, c, o);
  CHECK(c.mode == gateway::ClockMode::kLockstep);
  CHECK(c.ts_s == 0.001);
  CHECK(c.active == std::array<bool, 6>{false, true, false, true, false, false});
  CHECK(c.recover_count == 7);
  CHECK(c.deg_per_count[3] == 0.5);
  CHECK(c.max_deg[3] == 80.0);
  {
    std::ofstream f(path);
    f << "mode: wall\n\nrate_limit: 3\n";
  }
  CHECK_THROWS_WITH(gateway::load_gateway_config(path, c, o),
                    Catch::Contains("test_gateway_cfg.yaml:3:") && Catch::Contains("'rate_limit'") &&
                        Catch::Contains("allowed"));
  {
    std::ofstream f(path);
    f << "fingers: [index, pinky]\n";
  }
  CHECK_THROWS_WITH(gateway::load_gateway_config(path, c, o), Catch::Contains("pinky"));
  {
    std::ofstream f(path);
    f << "deadline_ts: 0.5\n";
  }
  CHECK_THROWS_WITH(gateway::load_gateway_config(path, c, o), Catch::Contains("deadline_ts"));
  CHECK_THROWS_AS(gateway::load_gateway_config("/nonexistent/gw.yaml", c, o), FileError);
}
