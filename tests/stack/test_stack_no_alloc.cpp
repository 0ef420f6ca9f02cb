// Counts heap allocations on the per-cycle paths: GatewayCore (valid and rogue commands,
// deadlines, e-stop), GatewayNode::spin_once over the fake bus, PlantCore::step with a CSV log.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "alloc_counter.hpp"

#include "digitus/gateway/gateway_node.hpp"
#include "digitus/plant/plant_node.hpp"


using namespace digitus;

TEST_CASE("gateway core - 10000 ticks of valid and rogue commands allocate nothing", "[alloc]") {
  gateway::GatewayCore core{gateway::GatewayConfig{}};
  std::array<bus::FingerState, 6> st{};
  bus::Actuation a;
  bus::GatewayStatus gs;
  std::uint64_t now = 1'000'000'000, seq = 0;
  const long before = digitus::testing::allocations();
  for (std::uint64_t k = 0; k < 10000; ++k, now += 10'000'000) {
    bus::EncoderSample e;
    e.tick = k;
    e.counts.fill(static_cast<std::int32_t>(k % 70));
    (void)core.on_encoder(e, now, st);
    for (std::uint8_t f = 0; f < 6; ++f) {
      if (f == 4 && (k / 100) % 2 == 1) continue;  // little's controller comes and goes
      bus::MotorCommand c;
      c.finger = f;
      c.tick = k;
      c.seq = ++seq;
      c.duty_pct = (k % 7 == 0) ? std::nan("") : 10.0 * std::sin(0.01 * static_cast<double>(k));
      (void)core.on_command(c, now + 100'000);
    }
    if (k == 5000) core.on_estop(true);
    if (k == 5100) core.on_estop(false);
    (void)core.check_deadlines(now + 5'000'000);
    (void)core.ready(now + 5'000'000);
    core.actuation(a);
    core.status(gs);
  }
  CHECK(digitus::testing::allocations() - before == 0);
  CHECK(core.counters(4).safe_transitions > 10);  // the loop did exercise the SAFE path
}

TEST_CASE("gateway node spin_once over the fake bus allocates nothing after warm-up", "[alloc]") {
  bus::ParticipantConfig pc;
  pc.vendor = bus::Vendor::kFake;
  pc.domain_id = 204;
  bus::Participant p(pc);
  gateway::GatewayNodeOptions opt;
  opt.verbose = false;
  gateway::GatewayNode node(p, gateway::GatewayConfig{}, opt);
  bus::Writer<bus::EncoderSample> enc(p);
  bus::Writer<bus::MotorCommand> cmd(p);
  std::uint64_t now = 1'000'000'000, seq = 0;
  long before = 0;
  for (std::uint64_t k = 0; k < 3000; ++k, now += 10'000'000) {
    if (k == 100) before = digitus::testing::allocations();
    bus::EncoderSample e;
    e.tick = k;
    (void)enc.write(e);
    node.spin_once(now);
    for (std::uint8_t f = 0; f < 6; ++f) {
      bus::MotorCommand c;
      c.finger = f;
      c.tick = k;
      c.seq = ++seq;
      c.duty_pct = 3.0;
      (void)cmd.write(c);
    }
    node.spin_once(now + 200'000);
  }
  CHECK(digitus::testing::allocations() - before == 0);
}

TEST_CASE("plant core - 10000 steps with a CSV log allocate nothing", "[alloc]") {
  plant::PlantConfig c;
  c.mode = plant::ClockMode::kLockstep;
  plant::PlantCore core(c, plant_sim::default_hand_params());
  std::FILE* log = std::tmpfile();
  REQUIRE(log != nullptr);
  static char buf[1 << 16];
  std::setvbuf(log, buf, _IOFBF, sizeof buf);
  bus::TrajectoryWindow w;
  w.finger = 1;
  for (int i = 0; i < 64; ++i) (void)w.setpoints_deg.push_back(i);
  std::fprintf(log, "warm-up %g\n", 1.5);
  const long before = digitus::testing::allocations();
  for (std::uint64_t k = 0; k < 10000; ++k) {
    bus::EncoderSample e;
    bus::SimClock clk;
    core.sample(e, clk, k);
    bus::Actuation a;
    a.tick = k;
    a.duty_pct.fill(20.0 * std::sin(0.003 * static_cast<double>(k)));
    (void)core.offer(a);
    w.tick = k;
    core.set_window(w);
    core.step(log);
  }
  CHECK(digitus::testing::allocations() - before == 0);
  std::fclose(log);
}
