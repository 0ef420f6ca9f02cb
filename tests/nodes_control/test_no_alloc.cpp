// The per-cycle path of the finger and trajectory nodes allocates nothing: FingerChannel::
// on_state, FingerNode::spin_once (state + window in, command out over the fake bus), and
// TrajectoryNode::spin_once (SimClock in, six windows out). Counts every allocation with
// tests/support/alloc_counter (not under AddressSanitizer).
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>

#include "alloc_counter.hpp"

#include "digitus/finger/finger_node.hpp"
#include "digitus/trajectory_node/trajectory_node.hpp"


using namespace digitus;
using Clock = bus::Trigger::Clock;

TEST_CASE("finger node and trajectory node ticks allocate nothing", "[no_alloc]") {
  bus::ParticipantConfig pc;
  pc.vendor = bus::Vendor::kFake;
  pc.domain_id = 159;
  bus::Participant p(pc);
  const auto lib = trajectory::GraspLibrary::defaults();
  trajectory_node::TrajectoryNode traj(
      p, lib, trajectory::make_generator_config(lib),
      trajectory::parse_script("0.1,power\n", trajectory::ScriptFormat::kCsv, lib));
  finger::FingerNodeConfig fc;
  fc.fingers = {0, 1, 2, 3, 4, 5};
  fc.lockstep = true;
  finger::FingerNode fing(p, controller::zoh_integrator_lag(3.0, 0.03, 0.01), fc);
  bus::Writer<bus::SimClock> clock(p);
  bus::Writer<bus::FingerState> state(p);
  bus::Reader<bus::MotorCommand> commands(p);
  auto one_tick = [&](std::uint64_t k) {
    bus::SimClock c;
    c.tick = k;
    REQUIRE(clock.write(c) == bus::WriteStatus::kOk);
    REQUIRE(traj.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 6);
    for (std::uint8_t f = 0; f < 6; ++f) {
      bus::FingerState s;
      s.finger = f;
      s.tick = k;
      s.position_deg = 0.1 * static_cast<double>(k);
      REQUIRE(state.write(s) == bus::WriteStatus::kOk);
    }
    REQUIRE(fing.spin_once(Clock::now() + std::chrono::milliseconds(100)) == 6);
  };
  for (std::uint64_t k = 0; k < 20; ++k) one_tick(k);  // warm-up (first samples may allocate)
  const long before = digitus::testing::allocations();
  for (std::uint64_t k = 20; k < 220; ++k) one_tick(k);
  const long during = digitus::testing::allocations() - before;
  if (digitus::testing::allocation_counting_available()) CHECK(during == 0);
  bus::MotorCommand m;
  CHECK(commands.latest(m));
  CHECK(m.tick == 219);
}
