// The monitor over the in-process fake bus: messages with known errors, modes, stamps and
// intents in; the report's figures checked against sums computed here.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <catch2/catch.hpp>

#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "digitus/launch/monitor.hpp"
#include "digitus/launch/plant_log.hpp"
#include "digitus/node/realtime.hpp"
#include "digitus/launch/stall_watch.hpp"
#include "digitus/node/realtime.hpp"
#include "fake_bus.hpp"

using namespace digitus;

namespace {
bus::Participant fake(int domain) { return test::fake_bus(domain); }
bus::TrajectoryWindow window(std::uint8_t f, std::uint64_t k, double first, double slope) {
  bus::TrajectoryWindow w;
  w.finger = f;
  w.tick = k;
  w.dt = 0.01;
  for (int i = 0; i < 21; ++i) (void)w.setpoints_deg.push_back(first + slope * i);
  return w;
}
// A monitor at Ts = 10 ms on the fake bus, its receive clock the test's (`now`), with the
// writers the tick-by-tick tests use.
struct TickRig {
  std::uint64_t now = 5'000'000'000ULL;
  bus::Participant p;
  launch::Monitor mon;
  bus::Writer<bus::FingerState> ws;
  bus::Writer<bus::MotorCommand> wc;
  bus::Writer<bus::GatewayStatus> wg;
  explicit TickRig(int domain)
      : p(fake(domain)), mon(p, options(now)), ws(p), wc(p), wg(p) {}
  // FingerState k of finger f stamped `stamp` by its writer, read by the monitor at `read`.
  void state(std::uint8_t f, std::uint64_t k, std::uint64_t stamp, std::uint64_t read) {
    now = read;
    bus::FingerState st;
    st.finger = f;
    st.tick = k;
    st.stamp_ns = stamp;
    st.position_deg = 1.0;
    REQUIRE(ws.write(st) == bus::WriteStatus::kOk);
  }
  // MotorCommand k of finger f, likewise.
  void command(std::uint8_t f, std::uint64_t k, std::uint64_t stamp, std::uint64_t read) {
    now = read;
    bus::MotorCommand c;
    c.finger = f;
    c.tick = k;
    c.seq = k;
    c.stamp_ns = stamp;
    REQUIRE(wc.write(c) == bus::WriteStatus::kOk);
  }
  static launch::MonitorOptions options(std::uint64_t& now) {
    launch::MonitorOptions o;
    o.ts = 0.01;
    o.clock = [&now] { return now; };
    return o;
  }
};
constexpr std::uint64_t kMs = 1'000'000ULL;
}  // namespace

TEST_CASE("percentiles: nearest rank, as a sorted brute force gives it") {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const auto p = launch::percentiles(v);
  CHECK(p.p50 == 50);
  CHECK(p.p99 == 99);
  CHECK(p.max == 100);
  CHECK(launch::percentiles({7.0}).p99 == 7.0);
  CHECK(launch::percentiles({}).count == 0);
}

TEST_CASE("monitor: tracking, deadline misses, safe transitions, latencies, node stats") {
  bus::Participant p = fake(161);
  // The receive clock advances one 10 ms tick per loop pass, so the SAFE episodes fall
  // after the start-up (the first 10 ticks from the first command).
  std::uint64_t now = 1'000'000'000ULL;
  launch::MonitorOptions mopt;
  mopt.clock = [&now] { return now; };
  launch::Monitor mon(p, mopt);
  bus::Writer<bus::TrajectoryWindow> ww(p);
  bus::Writer<bus::FingerState> ws(p);
  bus::Writer<bus::MotorCommand> wc(p);
  bus::Writer<bus::Actuation> wa(p);
  bus::Writer<bus::GatewayStatus> wg(p);
  bus::Writer<bus::NodeStatus> wn(p);
  bus::Writer<bus::GraspIntent> wi(p);

  // Index finger (1): w(k) = k, y(k) = k - e(k) with e alternating +2/-1; u(k) = 10 + k.
  // Ticks 0..99; the command of ticks 10 and 20 never comes.
  const int n = 100;
  double iae = 0, se = 0, emax = 0;
  for (int k = 0; k < n; ++k) {
    now += 10'000'000ULL;
    const double e = (k % 2 == 0) ? 2.0 : -1.0;
    iae += std::abs(e) * 0.01;
    se += e * e;
    emax = std::max(emax, std::abs(e));
    REQUIRE(ww.write(window(1, k, k, 1.0)) == bus::WriteStatus::kOk);
    bus::FingerState s;
    s.finger = 1;
    s.tick = k;
    s.stamp_ns = 1'000'000 + static_cast<std::uint64_t>(k) * 10'000'000;
    s.position_deg = k - e;
    REQUIRE(ws.write(s) == bus::WriteStatus::kOk);
    if (k != 10 && k != 20) {
      bus::MotorCommand c;
      c.finger = 1;
      c.tick = k;
      c.duty_pct = 10 + k;
      REQUIRE(wc.write(c) == bus::WriteStatus::kOk);
    }
    bus::Actuation a;
    a.tick = k;
    a.stamp_ns = s.stamp_ns + 250'000 + static_cast<std::uint64_t>(k) * 1000;  // 250 + k us
    a.duty_pct[1] = 10 + k;
    REQUIRE(wa.write(a) == bus::WriteStatus::kOk);
    REQUIRE(wa.write(a) == bus::WriteStatus::kOk);  // a repeat does not count twice
    bus::GatewayStatus g;
    g.mode[1] = (k >= 30 && k < 40) || (k >= 60 && k < 62) ? 2 : 1;  // two SAFE episodes
    g.safe_transitions[1] = (k >= 30 ? 1 : 0) + (k >= 60 ? 1 : 0);  // as the gateway counts
    g.invalid_commands = 3;
    REQUIRE(wg.write(g) == bus::WriteStatus::kOk);
  }
  now += 10'000'000ULL;
  bus::GatewayStatus g_end;  // SAFE after the last state: the end of the run, counted apart
  g_end.mode[1] = 2;
  g_end.safe_transitions[1] = 3;
  g_end.invalid_commands = 3;
  REQUIRE(wg.write(g_end) == bus::WriteStatus::kOk);
  bus::NodeStatus st;
  (void)st.node.assign("finger-index");
  st.step_median_us = 12.5;
  st.step_p99_us = 40.0;
  REQUIRE(wn.write(st) == bus::WriteStatus::kOk);
  (void)st.node.assign("finger_thumb_ring");
  st.step_median_us = 7.0;
  REQUIRE(wn.write(st) == bus::WriteStatus::kOk);

  // A new grasp, then a window that merely continues the old plan (not a replan), then one
  // that changes it, then the command that acts on it: exactly one latency sample.
  bus::GraspIntent gi;
  gi.grasp_id = 4;
  gi.seq = 7;
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);
  REQUIRE(ww.write(window(1, 100, 100, 1.0)) == bus::WriteStatus::kOk);
  bus::MotorCommand c;
  c.finger = 1;
  c.tick = 100;
  REQUIRE(wc.write(c) == bus::WriteStatus::kOk);  // before the replan: does not act on it
  REQUIRE(ww.write(window(1, 101, 101, 0.0)) == bus::WriteStatus::kOk);
  c.tick = 101;
  REQUIRE(wc.write(c) == bus::WriteStatus::kOk);
  gi.seq = 9;  // seq 8 never came
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);  // same grasp again: not a new intent
  gi.seq = 10;
  gi.grasp_id = 2;
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);  // a change of grasp

  launch::NodeReport nr;
  nr.name = "ctl-index";
  nr.status_name = "finger-index";
  nr.restarts = 2;
  launch::NodeReport prefixed;
  prefixed.name = "controllers";
  prefixed.status_name = "finger_*";
  const auto rep = mon.report({nr, prefixed}, nullptr);
  INFO(rep.dump(2));
  const auto& f = rep.at("fingers").at("index");
  CHECK(f.at("samples") == n);
  CHECK(f.at("iae").get<double>() == Approx(iae).epsilon(1e-12));
  CHECK(f.at("rmse").get<double>() == Approx(std::sqrt(se / n)).epsilon(1e-12));
  CHECK(f.at("max_abs_error").get<double>() == emax);
  CHECK(f.at("deadline_misses") == 2);
  CHECK(f.at("safe_transitions") == 2);
  CHECK(f.at("safe_transitions_at_end") == 1);
  CHECK(f.at("energy_j").is_null());
  const auto& s2a = rep.at("latency_us").at("state_to_actuation");
  CHECK(s2a.at("count") == n);
  CHECK(s2a.at("p50").get<double>() == Approx(250 + 49));  // 250 + k us, k = 0..99
  CHECK(s2a.at("p99").get<double>() == Approx(250 + 98));
  const auto& i2c = rep.at("latency_us").at("intent_to_command");
  CHECK(i2c.at("count") == 1);
  CHECK(i2c.at("p50").get<double>() >= 0);
  CHECK(rep.at("latency_us").at("intent_to_motion").at("count") == 0);  // nothing moved after it
  // intents: 3 samples seen, seq 7..10, the changes of grasp with their first seq.
  const auto& in = rep.at("intents");
  CHECK(in.at("samples") == 3);
  CHECK(in.at("first_seq") == 7);
  CHECK(in.at("last_seq") == 10);
  CHECK(in.at("changes") == nlohmann::json::parse("[[7, 4], [10, 2]]"));
  const auto& node = rep.at("nodes").at("ctl-index");
  CHECK(node.at("restarts") == 2);
  CHECK(node.at("step_us").at("p50") == 12.5);
  CHECK(node.at("step_us").at("p99") == 40.0);
  CHECK(rep.at("nodes").at("controllers").at("step_us").at("p50") == 7.0);
  CHECK_FALSE(rep.at("nodes").contains("finger_thumb_ring"));  // reported as "controllers"
  CHECK(rep.at("gateway").at("invalid_commands") == 3);
  CHECK_FALSE(rep.at("fingers").contains("thumb"));  // nothing measured there
  const std::string table = launch::format_table(rep);
  CHECK_THAT(table, Catch::Contains("index") && Catch::Contains("ctl-index") &&
                        Catch::Contains("state_to_actuation"));
}

TEST_CASE(
    "monitor: intent_to_motion from the intent's receipt to the first FingerState one "
    "encoder count towards the new plan (any direction without windows)") {
  // The monitor's receive clock is the test's: every latency below is a difference of times
  // chosen here.
  std::uint64_t now = 1'000'000'000ULL;
  launch::MonitorOptions opt;
  opt.clock = [&now] { return now; };
  bus::Participant p = fake(163);
  launch::Monitor mon(p, opt);
  bus::Writer<bus::TrajectoryWindow> ww(p);
  bus::Writer<bus::FingerState> ws(p);
  bus::Writer<bus::GraspIntent> wi(p);
  const double count = launch::kEncoderCountDeg;
  CHECK(count == Approx(1.44));
  std::uint64_t tick[6] = {};
  auto state = [&](std::uint8_t f, double pos) {
    bus::FingerState st;
    st.finger = f;
    st.tick = ++tick[f];
    st.position_deg = pos;
    REQUIRE(ws.write(st) == bus::WriteStatus::kOk);
  };
  const std::uint64_t ms = 1'000'000ULL;
  // The old plans: index holds 10 deg; the thumb still rises towards 30 deg (+1 deg/tick).
  REQUIRE(ww.write(window(1, 0, 10.0, 0.0)) == bus::WriteStatus::kOk);
  REQUIRE(ww.write(window(0, 0, 20.0, 1.0)) == bus::WriteStatus::kOk);
  state(1, 10.0);
  state(0, 20.0);
  state(3, 50.0);  // ring: no window of it ever

  // Intent 1 (new grasp) at t1. The thumb keeps rising on its old plan (3 counts): that is
  // not a response to the intent. The new plans: index 10 -> up, thumb -> down.
  const std::uint64_t t1 = now = 2'000'000'000ULL;
  bus::GraspIntent gi;
  gi.grasp_id = 4;
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);
  now = t1 + 5 * ms;
  state(0, 20.0 + 3 * count);
  REQUIRE(ww.write(window(0, 1, 21.0, 1.0)) == bus::WriteStatus::kOk);  // old plan, shifted
  now = t1 + 10 * ms;
  REQUIRE(ww.write(window(1, 1, 10.0, 0.5)) == bus::WriteStatus::kOk);   // replan: up
  REQUIRE(ww.write(window(0, 2, 24.0, -1.0)) == bus::WriteStatus::kOk);  // replan: down
  now = t1 + 15 * ms;
  state(0, 20.0 + 4 * count);  // the thumb overshoots upwards: the wrong way for its new plan
  now = t1 + 20 * ms;
  state(1, 10.0 + 0.5 * count);  // half a count: not yet
  now = t1 + 30 * ms;
  state(1, 10.0 - count);  // a count the wrong way
  now = t1 + 40 * ms;
  state(1, 10.0 + count);  // one count towards the new plan: 40 ms
  now = t1 + 45 * ms;
  state(1, 10.0 + 2 * count);  // later motion of the same intent: no second sample
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);  // the same grasp again: not a new intent
  now = t1 + 60 * ms;
  state(1, 10.0 + 4 * count);

  // Intent 2 at t2: no new window for index or thumb (their plans do not change), so their
  // motion does not count; the ring, of which the monitor saw no window, counts in any
  // direction: 70 ms.
  const std::uint64_t t2 = now = 3'000'000'000ULL;
  gi.grasp_id = 2;
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);
  now = t2 + 30 * ms;
  state(1, 10.0 + 8 * count);
  now = t2 + 50 * ms;
  state(3, 50.0 - 0.9 * count);
  now = t2 + 70 * ms;
  state(3, 50.0 - count);
  now = t2 + 90 * ms;
  state(3, 50.0 - 3 * count);

  // Intent 3 at t3: nothing moves before the run ends: no sample.
  now = 4'000'000'000ULL;
  gi.grasp_id = 1;
  REQUIRE(wi.write(gi) == bus::WriteStatus::kOk);

  const auto rep = mon.report({}, nullptr);
  INFO(rep.dump(2));
  const auto& i2m = rep.at("latency_us").at("intent_to_motion");
  const double first_us = static_cast<double>((t1 + 40 * ms) - t1) / 1e3;
  const double second_us = static_cast<double>((t2 + 70 * ms) - t2) / 1e3;
  CHECK(i2m.at("count") == 2);
  CHECK(i2m.at("p50").get<double>() == Approx(first_us));  // nearest rank of 2: the first
  CHECK(i2m.at("p99").get<double>() == Approx(second_us));
  CHECK(i2m.at("max").get<double>() == Approx(second_us));
  CHECK_THAT(launch::format_table(rep), Catch::Contains("intent_to_motion"));
}

TEST_CASE("monitor + plant log: energy from the log, tracking from it when the bus saw nothing") {
  const std::string dir = std::string(DIGITUS_BINARY_DIR) + "/tests/launch/scratch-plantlog";
  std::filesystem::create_directories(dir);
  const std::string csv = dir + "/plant.csv";
  {
    std::ofstream out(csv);
    out << "t,finger,setpoint,position,duty,current,energy\n";
    for (int k = 0; k < 50; ++k) {  // ring: e = 0.5 always; thumb: set point unknown
      out << k * 0.02 << ",ring," << k << "," << k - 0.5 << ",1.0,0.1," << 0.01 * k << "\n";
      out << k * 0.02 << ",0,," << 3.0 << ",0,0," << 0.002 * k << "\n";
    }
  }
  const auto log = launch::read_plant_log(csv);
  REQUIRE(log.count("ring") == 1);
  REQUIRE(log.count("thumb") == 1);  // id 0 -> name
  bus::Participant p = fake(162);
  launch::Monitor mon(p);
  const auto rep = mon.report({}, &log);
  INFO(rep.dump(2));
  const auto& ring = rep.at("fingers").at("ring");
  CHECK(ring.at("energy_j").get<double>() == Approx(0.49));
  CHECK(ring.at("iae").get<double>() == Approx(0.5 * 0.02 * 50));
  CHECK(ring.at("rmse").get<double>() == Approx(0.5));
  CHECK(ring.at("source") == "plant_csv");
  CHECK(rep.at("fingers").at("thumb").at("iae").is_null());
  CHECK(rep.at("fingers").at("thumb").at("energy_j").get<double>() == Approx(0.098));
  CHECK(rep.at("latency_us").at("state_to_actuation").at("p50").is_null());

  std::ofstream(dir + "/bad.csv")
      << "t,finger,setpoint,position,duty,current,energy\n0,ring,1,x,0,0,0\n";
  CHECK_THROWS_WITH(launch::read_plant_log(dir + "/bad.csv"),
                    Catch::Contains("bad.csv:2:") && Catch::Contains("column 'position'") &&
                        Catch::Contains("'x' is not a number"));
  std::ofstream(dir + "/hdr.csv") << "t,finger,position\n";
  CHECK_THROWS_WITH(launch::read_plant_log(dir + "/hdr.csv"), Catch::Contains("column 'setpoint'"));
  // A duty decayed to a subnormal (seen in a 60 s run) is a number; an overflow is not.
  std::ofstream(dir + "/tiny.csv") << "t,finger,setpoint,position,duty,current,energy\n"
                                      "0,ring,1,2,4.9406564584124654e-324,0,0\n";
  const auto tiny = launch::read_plant_log(dir + "/tiny.csv");
  REQUIRE(tiny.at("ring").duty.size() == 1);
  CHECK(tiny.at("ring").duty[0] > 0.0);
  CHECK(tiny.at("ring").duty[0] < 1e-300);
  std::ofstream(dir + "/huge.csv") << "t,finger,setpoint,position,duty,current,energy\n"
                                      "0,ring,1,2,1e999,0,0\n";
  CHECK_THROWS_WITH(launch::read_plant_log(dir + "/huge.csv"), Catch::Contains("huge.csv:2:") && Catch::Contains("column 'duty'") && Catch::Contains("'1e999' is infinite"));
}

TEST_CASE("monitor: misses a machine stall explains and start-up misses are counted apart") {
  // The test's clock: states every 10 ms, each command 1 ms after its state, except the ticks
  // chosen below. Ticks 3 (start-up: within 10 ticks of the first command), 30 (command 12 ms
  // late, inside a 15 ms stall) and 60 (12 ms late, no stall near) are misses; only 60 is
  // outside both.
  TickRig rig(165);
  auto& [now, p, mon, ws, wc, wg] = rig;
  const std::uint64_t ms = kMs;
  std::vector<launch::Stall> stalls;
  for (std::uint64_t k = 1; k <= 80; ++k) {
    now = 5'000'000'000ULL + k * 10 * ms;
    bus::FingerState st;
    st.finger = 2;
    st.tick = k;
    st.position_deg = 10.0;
    REQUIRE(ws.write(st) == bus::WriteStatus::kOk);
    bus::GatewayStatus g;  // SAFE at tick 2 (the start-up) and from tick 70 (during the run)
    g.mode[2] = k == 2 || k == 70 ? 2 : 1;
    g.safe_transitions[2] = (k >= 2 ? 1 : 0) + (k >= 70 ? 1 : 0);
    REQUIRE(wg.write(g) == bus::WriteStatus::kOk);
    const bool late = k == 3 || k == 30 || k == 60;
    if (k == 30) stalls.push_back({0, now + 1 * ms, now + 16 * ms});
    now += late ? 12 * ms : 1 * ms;
    bus::MotorCommand c;
    c.finger = 2;
    c.tick = k;
    c.seq = k;
    REQUIRE(wc.write(c) == bus::WriteStatus::kOk);
  }
  const auto r = mon.report({}, nullptr, &stalls);
  const auto& f = r["fingers"]["middle"];
  CHECK(f["deadline_misses"] == 2);
  CHECK(f["deadline_misses_in_stalls"] == 1);
  CHECK(f["deadline_misses_at_start"] == 1);
  CHECK(f["safe_transitions_at_start"] == 1);
  CHECK(f["safe_transitions"] == 1);
  CHECK(f["safe_transitions_in_stalls"] == 0);
  REQUIRE(f["deadline_miss_ticks"].size() == 2);
  CHECK(f["deadline_miss_ticks"][0]["tick"] == 30);
  CHECK(f["deadline_miss_ticks"][1]["tick"] == 60);
  CHECK(f["deadline_miss_ticks"][1]["command_after_state_ms"].get<double>() == Approx(12.0));
  // Without the stall list nothing is explained.
  CHECK(mon.report({}, nullptr)["fingers"]["middle"]["deadline_misses_in_stalls"] == 0);
  // A stall shorter than Ts/2 explains nothing.
  std::vector<launch::Stall> short_one{{0, stalls[0].due_ns, stalls[0].due_ns + 4 * ms}};
  CHECK(mon.report({}, nullptr, &short_one)["fingers"]["middle"]["deadline_misses_in_stalls"] == 0);
}

TEST_CASE("monitor: SAFE transitions are the gateway's count, not its sampled modes") {
  // Index: ACTIVE in every status, yet the count rises by 2 (two episodes that ended between
  // samples), then a restarted gateway reports 1 (a smaller count: all new). Middle: never
  // ACTIVE, its count rises (OFF -> SAFE at start-up, no controller): not a fault.
  TickRig rig(169);
  auto& [now, p, mon, ws, wc, wg] = rig;
  const std::uint64_t ms = kMs;
  for (std::uint64_t k = 1; k <= 60; ++k) {
    now = 5'000'000'000ULL + k * 10 * ms;
    for (std::uint8_t f : {1, 2}) {
      bus::FingerState st;
      st.finger = f;
      st.tick = k;
      st.stamp_ns = now;
      REQUIRE(ws.write(st) == bus::WriteStatus::kOk);
    }
    bus::MotorCommand c;
    c.finger = 1;
    c.tick = k;
    c.stamp_ns = now + ms;
    REQUIRE(wc.write(c) == bus::WriteStatus::kOk);
    bus::GatewayStatus g;
    g.stamp_ns = now;
    g.mode[1] = 1;
    g.mode[2] = 2;
    g.safe_transitions[1] = k >= 50 ? 1 : k >= 30 ? 2 : 0;  // +2 at 30, restart at 50
    g.safe_transitions[2] = k >= 40 ? 1 : 0;
    REQUIRE(wg.write(g) == bus::WriteStatus::kOk);
  }
  const auto r = mon.report({}, nullptr);
  CHECK(r["fingers"]["index"]["safe_transitions"] == 3);
  CHECK(r["fingers"]["middle"]["safe_transitions"] == 0);
  // A 12 ms stall that ended 5 ms before the status of tick 30 explains its two transitions;
  // one that ended 40 ms before (more than 3 Ts) explains none.
  const std::uint64_t t30 = 5'000'000'000ULL + 300 * ms;
  std::vector<launch::Stall> near{{1, t30 - 17 * ms, t30 - 5 * ms}};
  CHECK(mon.report({}, nullptr, &near)["fingers"]["index"]["safe_transitions_in_stalls"] == 2);
  std::vector<launch::Stall> far{{1, t30 - 52 * ms, t30 - 40 * ms}};
  CHECK(mon.report({}, nullptr, &far)["fingers"]["index"]["safe_transitions_in_stalls"] == 0);
}

TEST_CASE("monitor: a command is late by the writers' stamps, not by when the monitor read it") {
  // States every 10 ms stamped by their writer. Every command is read 12 ms after its state
  // (the monitor itself late), stamped 1 ms after it: no miss, except tick 40, stamped 11 ms
  // after its state, and tick 50, unstamped (another host's clock): its receive times count.
  TickRig rig(168);
  launch::Monitor& mon = rig.mon;
  const std::uint64_t ms = kMs;
  for (std::uint64_t k = 1; k <= 60; ++k) {
    const std::uint64_t t = 5'000'000'000ULL + k * 10 * ms;
    rig.state(3, k, t, t + 100'000);  // read 0.1 ms after it was written
    rig.command(3, k, k == 40 ? t + 11 * ms : k == 50 ? 0 : t + 1 * ms, t + 12 * ms);
  }
  const auto f = mon.report({}, nullptr)["fingers"]["ring"];
  INFO(f.dump());
  CHECK(f["deadline_misses"] == 2);
  REQUIRE(f["deadline_miss_ticks"].size() == 2);
  CHECK(f["deadline_miss_ticks"][0]["tick"] == 40);
  CHECK(f["deadline_miss_ticks"][0]["command_after_state_ms"].get<double>() == Approx(11.0));
  CHECK(f["deadline_miss_ticks"][1]["tick"] == 50);
  CHECK(f["deadline_miss_ticks"][1]["command_after_state_ms"].get<double>() == Approx(11.9));
}

TEST_CASE("monitor: a machine stall is matched to a state by its stamp, not by its reading") {
  // The monitor reads every state 25 ms after the gateway stamped it (2.5 Ts: it runs at
  // SCHED_OTHER). Tick 40's command is 11 ms late by the stamps, after a 15 ms stall that
  // ended 5 ms before the state's stamp: explained (up to 2 Ts before the state). By the
  // monitor's reading the stall ended 30 ms before: it would not be.
  TickRig rig(171);
  launch::Monitor& mon = rig.mon;
  const std::uint64_t ms = kMs;
  for (std::uint64_t k = 1; k <= 60; ++k) {
    const std::uint64_t t = 5'000'000'000ULL + k * 10 * ms;
    rig.state(0, k, t, t + 25 * ms);
    rig.command(0, k, t + (k == 40 ? 11 : 1) * ms, t + 26 * ms);
  }
  const std::uint64_t t40 = 5'000'000'000ULL + 400 * ms;
  std::vector<launch::Stall> stalls{{0, t40 - 20 * ms, t40 - 5 * ms}};
  const auto f = mon.report({}, nullptr, &stalls)["fingers"]["thumb"];
  INFO(f.dump());
  CHECK(f["deadline_misses"] == 1);
  CHECK(f["deadline_misses_in_stalls"] == 1);
}

TEST_CASE("stall watch: overlaps_stall widens each stall and ignores short ones") {
  const std::vector<launch::Stall> s{{1, 1000, 6000}};       // 5 us long
  CHECK(launch::overlaps_stall(s, 6500, 7000, 0, 1000, 0));  // within `after`
  CHECK_FALSE(launch::overlaps_stall(s, 7500, 8000, 0, 1000, 0));
  CHECK(launch::overlaps_stall(s, 200, 600, 500, 0, 0));  // within `before`
  CHECK_FALSE(launch::overlaps_stall(s, 200, 400, 500, 0, 0));
  CHECK_FALSE(launch::overlaps_stall(s, 2000, 3000, 0, 0, 5001));  // shorter than min
  CHECK(launch::overlaps_stall(s, 2000, 3000, 0, 0, 5000));
  CHECK(launch::overlaps_stall(s, 2000, 3000, 0, 0, 5000, 100000));  // a window changes nothing
}

TEST_CASE("stall watch: stalls of one CPU close together count together") {
  // CPU 1 stopped 4 ms of every 6 ms (a throttled host), CPU 0 once for 3 ms: no single stall
  // reaches 10 ms.
  const std::uint64_t ms = 1'000'000ULL;
  std::vector<launch::Stall> s;
  for (std::uint64_t t = 100 * ms; t < 130 * ms; t += 6 * ms) s.push_back({1, t, t + 4 * ms});
  s.push_back({0, 101 * ms, 104 * ms});
  std::sort(s.begin(), s.end(),
            [](const launch::Stall& a, const launch::Stall& b) { return a.due_ns < b.due_ns; });
  CHECK_FALSE(launch::overlaps_stall(s, 110 * ms, 111 * ms, 0, 0, 10 * ms));  // one at a time
  // Within 20 ms CPU 1 lost 4 + 4 + 4 + 4 = 16 ms (stalls at 100, 106, 112, 118 ms).
  CHECK(launch::overlaps_stall(s, 110 * ms, 111 * ms, 0, 0, 10 * ms, 20 * ms));
  // Within 5 ms: one stall each, 4 ms.
  CHECK_FALSE(launch::overlaps_stall(s, 110 * ms, 111 * ms, 0, 0, 5 * ms, 5 * ms));
  // CPU 0's 3 ms does not add to CPU 1's: 4 + 3 within 5 ms of 100 ms is two CPUs.
  CHECK(launch::overlaps_stall(s, 99 * ms, 99 * ms, 1 * ms, 0, 4 * ms, 5 * ms));
  CHECK_FALSE(launch::overlaps_stall(s, 99 * ms, 99 * ms, 1 * ms, 0, 5 * ms, 5 * ms));
  // Outside the widened run: nothing.
  CHECK_FALSE(launch::overlaps_stall(s, 200 * ms, 210 * ms, 0, 5 * ms, 10 * ms, 20 * ms));
}

TEST_CASE("stall watch: period and threshold follow the sample time") {
  const auto at100 = launch::StallWatchOptions::for_sample_time(0.01);
  CHECK(at100.period_s == 0.001);  // Ts/2 = 5 ms: the 1 ms cap
  CHECK(at100.threshold_s == 0.002);
  const auto at1k = launch::StallWatchOptions::for_sample_time(0.001);
  CHECK(at1k.period_s == 0.0005);  // Ts/2
  CHECK(at1k.threshold_s == 0.0005);
  const auto at250 = launch::StallWatchOptions::for_sample_time(0.004);
  CHECK(at250.period_s == 0.001);
  CHECK(at250.threshold_s == 0.002);
  CHECK_THROWS_AS(launch::StallWatchOptions::for_sample_time(0.0), ConfigError);
  CHECK_THROWS_AS(launch::StallWatchOptions::for_sample_time(std::nan("")), ConfigError);
}

TEST_CASE("stall watch: runs and stops and reports what it could see") {
  launch::StallWatchOptions o;
  o.threshold_s = 0.002;
  launch::StallWatch w(o);
  w.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  w.stop();
  const auto r = launch::stall_report(w, 0);
  CHECK(r["threshold_ms"].get<double>() == Approx(2.0));
  CHECK(r["count"].get<std::size_t>() == r["stalls"].size());
  if (!r["conclusive"].get<bool>())  // not permitted SCHED_FIFO 99: it says so
    CHECK(r["watch"].get<std::string>().find("not permitted") != std::string::npos);
  for (const auto& s : r["stalls"]) CHECK(s["ms"].get<double>() > 2.0);
  // The kernel's preemption model, as node::kernel_preemption() reads this machine.
  const node::KernelPreemption k = node::kernel_preemption();
  CHECK(r["kernel_preemption"].get<std::string>() == k.model);
  CHECK(r["kernel_preemption_source"].get<std::string>() == k.source);
  CHECK_FALSE(k.source.empty());
}

TEST_CASE("monitor: touch samples and the largest force per finger, only when hand/touch has "
          "data") {
  bus::Participant p = fake(167);
  launch::Monitor mon(p, launch::MonitorOptions{});
  bus::Writer<bus::FingerState> ws(p);
  bus::Writer<bus::HandTouch> wt(p);
  for (std::uint8_t f = 0; f < bus::kFingerCount; ++f) {
    bus::FingerState s;
    s.finger = f;
    s.tick = 1;
    REQUIRE(ws.write(s) == bus::WriteStatus::kOk);
  }
  {
    const auto r = mon.report({}, nullptr);
    CHECK_FALSE(r.at("fingers").at("index").contains("touch_samples"));  // no data: no keys
  }
  // Sensor i (wire order: six each for index, middle, ring, little, thumb) carries i + 0.5 N
  // in the first sample and 100 N on the index's third sensor in the second.
  bus::HandTouch t;
  for (std::size_t i = 0; i < bus::HandTouch::kSensors; ++i) t.force_n[i] = i + 0.5;
  REQUIRE(wt.write(t) == bus::WriteStatus::kOk);
  t.force_n[2] = 100.0;
  REQUIRE(wt.write(t) == bus::WriteStatus::kOk);
  const auto r = mon.report({}, nullptr);
  const auto& fj = r.at("fingers");
  CHECK(fj.at("index").at("touch_samples") == 2);
  CHECK(fj.at("index").at("touch_max_force_n") == 100.0);
  CHECK(fj.at("middle").at("touch_max_force_n") == 11.5);  // sensors 6..11
  CHECK(fj.at("ring").at("touch_max_force_n") == 17.5);
  CHECK(fj.at("little").at("touch_max_force_n") == 23.5);
  CHECK(fj.at("thumb").at("touch_max_force_n") == 29.5);   // sensors 24..29
  CHECK_FALSE(fj.at("thumb_abduction").contains("touch_samples"));  // the rotator has none
}
