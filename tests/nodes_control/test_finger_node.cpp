// FingerNode over the in-process fake bus: commands per finger, holds and their reasons in
// NodeStatus, step statistics, the lockstep wait for the window of the tick.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/finger/finger_node.hpp"

using namespace digitus;
using Clock = bus::Trigger::Clock;

namespace {
constexpr double kTs = 0.01;
int g_domain = 130;  // fake domains, one per test case

controller::CarimaModel model() { return controller::zoh_integrator_lag(3.0, 0.03, kTs); }

bus::ParticipantConfig fake_config() {
  bus::ParticipantConfig c;
  c.vendor = bus::Vendor::kFake;
  c.domain_id = g_domain++;
  return c;
}

struct Harness {
  bus::Participant p{fake_config()};
  bus::Writer<bus::FingerState> state{p};
  bus::Writer<bus::TrajectoryWindow> window{p};
  bus::Reader<bus::MotorCommand> commands{p, [] {
                                            bus::ReaderOptions<bus::MotorCommand> o;
                                            o.queue_depth = 256;
                                            return o;
                                          }()};
  bus::Reader<bus::NodeStatus> status{p};

  void send_state(std::uint8_t f, std::uint64_t k, double y) {
    bus::FingerState s;
    s.finger = f;
    s.tick = k;
    s.position_deg = y;
    REQUIRE(state.write(s) == bus::WriteStatus::kOk);
  }
  void send_window(std::uint8_t f, std::uint64_t k0, double base) {
    bus::TrajectoryWindow w;
    w.finger = f;
    w.tick = k0;
    w.dt = kTs;
    for (int i = 0; i < 21; ++i)
      (void)w.setpoints_deg.push_back(base + static_cast<double>(k0 + i));
    REQUIRE(window.write(w) == bus::WriteStatus::kOk);
  }
  /// The window (base) and the state of tick k for finger f, one step of `node` that must
  /// publish, and the commands it wrote.
  std::vector<bus::MotorCommand> step_tick(finger::FingerNode& node, std::uint8_t f,
                                           std::uint64_t k, double base) {
    send_window(f, k, base);
    send_state(f, k, 0.0);
    REQUIRE(node.spin_once(Clock::now() + std::chrono::seconds(1)) == 1);
    return drain();
  }
  std::vector<bus::MotorCommand> drain() {
    std::vector<bus::MotorCommand> out;
    bus::MotorCommand c;
    while (commands.take(c)) out.push_back(c);
    return out;
  }
};

// An independent GPC-preview controller stepped as a channel must be: y = 0 on the window
// of tick 0 (Harness::send_window base 0), then on that of tick 1 (base 50). Its two duties.
std::array<double, 2> reference_duties() {
  auto ref = controller::make_controller(controller::ControllerKind::kGpcPreview, model());
  ref->reset(0.0, 0.0);
  std::vector<double> w(21);
  std::array<double, 2> u{};
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 21; ++i) w[i] = 50.0 * k + k + i;
    (void)ref->step(0.0, w.data(), 21, u[k]);
  }
  return u;
}

finger::FingerNodeConfig config(std::vector<std::uint8_t> fingers) {
  finger::FingerNodeConfig c;
  c.fingers = std::move(fingers);
  c.channel.ts = kTs;
  return c;
}
}  // namespace

TEST_CASE("multi-finger node: one command per finger and tick, duties of an independent controller",
          "[finger_node]") {
  Harness h;
  finger::FingerNode node(h.p, model(), config({1, 2}));
  auto ref_index = controller::make_controller(controller::ControllerKind::kGpcPreview, model());
  auto ref_middle = controller::make_controller(controller::ControllerKind::kGpcPreview, model());
  ref_index->reset(0.0, 0.0);
  ref_middle->reset(20.0, 0.0);
  std::vector<double> w(21);
  for (std::uint64_t k = 0; k < 20; ++k) {
    h.send_window(1, k, 0.0);
    h.send_window(2, k, 40.0);
    h.send_window(3, k, 0.0);  // not ours: ignored
    h.send_state(1, k, 0.0);
    h.send_state(2, k, 20.0);
    REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 2);
    const auto cmds = h.drain();
    REQUIRE(cmds.size() == 2);
    for (const auto& c : cmds) {
      CHECK(c.tick == k);
      CHECK(c.seq == k + 1);  // strictly increasing per finger
      const double base = c.finger == 1 ? 0.0 : 40.0;
      for (int i = 0; i < 21; ++i) w[i] = base + static_cast<double>(k + i);
      double u_ref = 0;
      (void)(c.finger == 1 ? ref_index : ref_middle)
          ->step(c.finger == 1 ? 0.0 : 20.0, w.data(), 21, u_ref);
      REQUIRE((c.finger == 1 || c.finger == 2));
      CHECK(c.duty_pct == Approx(u_ref).margin(1e-12));
    }
  }
  const auto st = node.make_status();
  CHECK(st.mode == bus::NodeStatus::kRunning);
  CHECK(std::string(st.node.view()) == "finger_index_middle");
  CHECK(std::string(st.text.view()).find("index: running") != std::string::npos);
  CHECK(st.step_median_us > 0.0);
  CHECK(st.step_p99_us >= st.step_median_us);
  CHECK(st.step_max_us >= st.step_p99_us);
}

TEST_CASE("no window: a safe hold (duty 0) and NodeStatus says why", "[finger_node]") {
  Harness h;
  auto cfg = config({1});
  cfg.window_wait_s = 0.005;
  finger::FingerNode node(h.p, model(), cfg);
  h.send_state(1, 0, 10.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  const auto cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].duty_pct == 0.0);
  node.publish_status();
  bus::NodeStatus st;
  REQUIRE(h.status.latest(st));
  CHECK(st.mode == bus::NodeStatus::kDegraded);
  CHECK(std::string(st.text.view()) == "index: hold, no trajectory window");
}

TEST_CASE("no fresh state: no command, a miss, the reason in NodeStatus, and the law goes on",
          "[finger_node]") {
  // A late state is reported, not answered with a guess: a hold for the tick the plant
  // "should be at" once beat the real command of that tick to the gateway after a machine
  // stall (docs/finger-node.md). The gateway's deadline takes a silent finger SAFE.
  Harness h;
  auto cfg = config({4});
  cfg.state_timeout_s = 0.02;
  finger::FingerNode node(h.p, model(), cfg);
  h.send_window(4, 5, 30.0);
  h.send_state(4, 5, 10.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  auto cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].duty_pct != 0.0);
  // No more states for 10 timeouts: misses counted, the reason shown, nothing commanded.
  const auto until = Clock::now() + std::chrono::milliseconds(200);
  while (Clock::now() < until) (void)node.spin_once(until);
  CHECK(h.drain().empty());
  const auto st = node.make_status();
  CHECK(st.mode == bus::NodeStatus::kDegraded);
  CHECK(std::string(st.text.view()) == "little: hold, no fresh finger state");
  CHECK(st.deadline_misses >= 5);
  CHECK(node.channel(0).counters().state_timeouts == st.deadline_misses);
  // States resume one tick later (tick 6 skipped): the law goes on, no restart; its command
  // equals the same controller stepped on the same two states without the wait.
  h.send_window(4, 7, 30.0);
  h.send_state(4, 7, 10.5);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == 7);
  CHECK(cmds[0].seq == 2);
  auto ref = controller::make_controller(controller::ControllerKind::kGpcPreview, model());
  ref->reset(10.0, 0.0);
  std::vector<double> w(21);
  double u_ref = 0;
  for (int i = 0; i < 21; ++i) w[i] = 30.0 + 5 + i;
  (void)ref->step(10.0, w.data(), 21, u_ref);
  for (int i = 0; i < 21; ++i) w[i] = 30.0 + 7 + i;
  (void)ref->step(10.5, w.data(), 21, u_ref);
  CHECK(cmds[0].duty_pct == Approx(u_ref).margin(1e-12));
  CHECK(node.channel(0).counters().restarts == 1);  // the first start only
  CHECK(node.make_status().mode == bus::NodeStatus::kRunning);
}

TEST_CASE("a state waiting for its window is stepped when the next state comes", "[finger_node]") {
  // Wall mode: the state of tick 6 waits for its window, the state of tick 7 comes first (states
  // bunched after a stall). The wait ends: tick 6 is stepped with the newest window there is,
  // then tick 7; no miss. Before, tick 7 dropped tick 6 (a miss; security_stack_fastdds in CI).
  // Ticks the node never sees (overwritten in the hand-off) are still misses.
  Harness h;
  auto cfg = config({2});
  cfg.window_wait_s = 1.0;  // longer than the test: only a new state ends the wait
  finger::FingerNode node(h.p, model(), cfg);
  h.send_window(2, 5, 0.0);
  h.send_state(2, 5, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  REQUIRE(h.drain().size() == 1);
  h.send_state(2, 6, 0.0);  // no window of tick 6
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(30)) == 0);
  h.send_state(2, 7, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  auto cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == 6);
  CHECK(cmds[0].duty_pct != 0.0);  // the law, on the window of tick 5 aligned to 6
  h.send_window(2, 7, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == 7);
  // Nothing lost: 6 and 7 may be late (a spin waits until the state timeout, 2 Ts, at most;
  // under TSan it may not wait at all), each then a miss, but both are answered.
  const std::uint64_t misses = node.deadline_misses();
  CHECK(misses <= 2);
  CHECK(node.channel(0).counters().commands == 3);  // ticks 5, 6 and 7
  CHECK(node.channel(0).counters().restarts == 1);  // one law throughout
  // Tick 8 waits; 9 and 10 come before the node looks: 9 is never seen (a miss), 8 is stepped
  // when 10 shows up, then 10.
  h.send_state(2, 8, 0.0);
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(30)) == 0);
  h.send_state(2, 9, 0.0);
  h.send_state(2, 10, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == 8);
  h.send_window(2, 10, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 1);
  cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == 10);
  CHECK(node.deadline_misses() >= misses + 1);  // 9 never seen (8 and 10 may be late too)
  CHECK(node.make_status().deadline_misses == node.deadline_misses());
  CHECK(node.channel(0).counters().commands == 5);  // 5, 6, 7, 8, 10
}

TEST_CASE("wall mode waits only for a window on its way: none yet or a stale one, no wait",
          "[finger_node]") {
  Harness h;
  auto cfg = config({3});
  cfg.window_wait_s = 1.0;  // longer than every spin below: a wait would show as 0 steps
  finger::FingerNode node(h.p, model(), cfg);
  // No window has come (the trajectory not matched yet): the hold steps at once.
  h.send_state(3, 1, 0.0);
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 1);
  CHECK(h.drain().size() == 1);
  // Windows flow (tick 2's came): the state of tick 3 waits for its own.
  h.send_window(3, 2, 0.0);
  h.send_state(3, 2, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 1);
  REQUIRE(h.drain().size() == 1);
  h.send_state(3, 3, 0.0);
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(30)) == 0);
  h.send_window(3, 3, 0.0);
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 1);
  CHECK(h.drain().size() == 1);
  // The windows stop: once the newest is older than max_window_age ticks, no wait.
  const auto stale = static_cast<std::uint64_t>(3 + cfg.channel.max_window_age + 1);
  h.send_state(3, stale - 1, 0.0);  // still within max_window_age: it waits
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(30)) == 0);
  const std::uint64_t misses = node.deadline_misses();  // ticks 4.. never sent count too
  h.send_state(3, stale, 0.0);  // ends the wait of stale - 1; itself steps at once
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 1);
  auto cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == stale - 1);
  CHECK(cmds[0].duty_pct != 0.0);  // the window of tick 3, aged max_window_age: the law
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 1);
  cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].tick == stale);
  CHECK(cmds[0].duty_pct == 0.0);  // stale window: a hold
  CHECK(node.deadline_misses() <= misses + 2);  // nothing lost; stale - 1 and stale may be late
}

TEST_CASE("lockstep: the state waits for the window of its own tick", "[finger_node]") {
  Harness h;
  auto cfg = config({1});
  cfg.lockstep = true;
  cfg.lockstep_wait_s = 2.0;
  finger::FingerNode node(h.p, model(), cfg);
  (void)h.step_tick(node, 1, 0, 0.0);
  // Tick 1: the state comes first; the window of tick 1 (a different ramp) 30 ms later.
  h.send_state(1, 1, 0.0);
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    h.send_window(1, 1, 50.0);
  });
  int n = 0;
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (n == 0 && Clock::now() < until) n = node.spin_once(until);
  late.join();
  REQUIRE(n == 1);
  const auto cmds = h.drain();
  REQUIRE(cmds.size() == 1);
  CHECK(cmds[0].duty_pct == Approx(reference_duties()[1]).margin(1e-12));
}

TEST_CASE("a repeated state of the tick last commanded gets the same command, no second step",
          "[finger_node]") {
  // The gateway repeats a state while that tick's command has not reached it (a lockstep
  // plant re-announcing its tick); the first command may have been lost.
  Harness h;
  auto cfg = config({1});
  cfg.lockstep = true;
  cfg.lockstep_wait_s = 2.0;
  finger::FingerNode node(h.p, model(), cfg);
  const auto first = h.step_tick(node, 1, 0, 0.0);
  REQUIRE(first.size() == 1);
  h.send_state(1, 0, 0.0);  // tick 0 again
  REQUIRE(node.spin_once(Clock::now() + std::chrono::seconds(1)) == 1);
  const auto again = h.drain();
  REQUIRE(again.size() == 1);
  CHECK(again[0].tick == 0);
  CHECK(again[0].seq == first[0].seq);
  CHECK(again[0].duty_pct == first[0].duty_pct);
  CHECK(again[0].stamp_ns == first[0].stamp_ns);
  CHECK(node.resent_commands() == 1);
  CHECK(node.deadline_misses() == 0);
  // Tick 1: the duty of a controller stepped twice (ticks 0 and 1), not three times.
  const auto next = h.step_tick(node, 1, 1, 50.0);
  REQUIRE(next.size() == 1);
  CHECK(next[0].seq == first[0].seq + 1);
  const auto ref = reference_duties();
  CHECK(first[0].duty_pct == Approx(ref[0]).margin(1e-12));
  CHECK(next[0].duty_pct == Approx(ref[1]).margin(1e-12));
}

TEST_CASE("window wait: by default ts/2 at 100 Hz and none at 1 kHz, a set value wins",
          "[finger_node]") {
  finger::FingerNodeConfig c;
  c.channel.ts = 0.01;
  CHECK(c.effective_window_wait() == Approx(0.005));
  c.channel.ts = 0.005;  // the limit: still waits
  CHECK(c.effective_window_wait() == Approx(0.0025));
  c.channel.ts = 0.001;
  CHECK(c.effective_window_wait() == 0.0);
  c.window_wait_s = 0.0002;
  CHECK(c.effective_window_wait() == Approx(0.0002));
  c.lockstep = true;  // lockstep waits for the exact window, whatever the rate
  CHECK(c.effective_window_wait() == Approx(c.lockstep_wait_s));
}

TEST_CASE("lockstep: a late state is no fault (no hold, no restart)", "[finger_node]") {
  Harness h;
  auto cfg = config({1});
  cfg.lockstep = true;
  cfg.state_timeout_s = 0.01;
  finger::FingerNode node(h.p, model(), cfg);
  h.send_window(1, 0, 0.0);
  h.send_state(1, 0, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::seconds(1)) == 1);
  (void)h.drain();
  const auto until = Clock::now() + std::chrono::milliseconds(100);  // 10 state timeouts
  while (Clock::now() < until) (void)node.spin_once(until);
  CHECK(h.drain().empty());
  CHECK(node.channel(0).hold_reason() == finger::HoldReason::kNone);
  h.send_window(1, 1, 0.0);
  h.send_state(1, 1, 0.0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::seconds(1)) == 1);
  CHECK(node.channel(0).counters().restarts == 1);  // only the first start
}

TEST_CASE("config: YAML keys, unknown keys and bad values named", "[finger_node]") {
  CHECK(finger::parse_fingers("index,thumb_abduction") == std::vector<std::uint8_t>{1, 5});
  CHECK(finger::parse_fingers("all").size() == 6);
  CHECK_THROWS_WITH(finger::parse_fingers("index,pinky"),
                    Catch::Contains("unknown finger 'pinky'"));
  CHECK_THROWS_WITH(finger::parse_fingers("index,index"), Catch::Contains("twice"));
  const std::string dir = DIGITUS_BINARY_DIR "/tests/nodes_control";
  const std::string good = dir + "/finger_good.yaml", bad = dir + "/finger_bad.yaml";
  {
    std::FILE* f = std::fopen(good.c_str(), "w");
    std::fputs("fingers: [ring, little]\ncontroller: pi\npreview: 10\nlockstep: true\n", f);
    std::fclose(f);
    f = std::fopen(bad.c_str(), "w");
    std::fputs("fingers: ring\n\npreveiw: 10\n", f);
    std::fclose(f);
  }
  const auto c = finger::finger_config_from_yaml(good);
  CHECK(c.fingers == std::vector<std::uint8_t>{3, 4});
  CHECK(c.kind == controller::ControllerKind::kPi);
  CHECK(c.channel.preview == 10);
  CHECK(c.lockstep);
  CHECK_THROWS_WITH(finger::finger_config_from_yaml(bad),
                    Catch::Contains("finger_bad.yaml:3: unknown field 'preveiw'"));
  auto v = config({1});
  v.channel.preview = 64;
  CHECK_THROWS_WITH(v.validate(), Catch::Contains("'preview' must be in 0..63"));
  // The shipped example file spells out the embedded defaults.
  auto shipped =
      finger::finger_config_from_yaml(DIGITUS_SOURCE_DIR "/nodes/finger/config/finger.yaml");
  shipped.validate();
  finger::FingerNodeConfig defaults;
  defaults.fingers = {1};
  CHECK(finger::to_yaml(shipped) == finger::to_yaml(defaults));
  bus::Participant p(fake_config());
  auto m = model();
  m.ts = 0.001;
  CHECK_THROWS_AS(finger::FingerNode(p, m, config({1})), ConfigError);
}
