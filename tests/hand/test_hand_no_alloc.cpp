// The backend's tick (encode, write, read with resync, parse, hand-off) allocates nothing:
// 300 exchanges with the emulator over a pty, faults included, between two counter reads.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>

#include "alloc_counter.hpp"
#include "digitus/gateway/ability_hand_backend.hpp"
#include "digitus/hand_emulator/hand_emulator.hpp"

using namespace digitus;

TEST_CASE("hand backend: exchange_once, take_encoder and send allocate nothing") {
  if (!testing::allocation_counting_available()) {
    WARN("allocation counting is off under AddressSanitizer");
    return;
  }
  {  // the counter can fail
    const long a = testing::allocations();
    testing::allocate_once();
    REQUIRE(testing::allocations() == a + 1);
  }
  for (bool stuffing : {true, false}) {
    gateway::PtyPair pty;
    hand_emulator::EmulatorOptions eo;
    eo.stuffing = stuffing;
    hand_emulator::HandEmulator emu(eo);
    std::atomic<bool> stop{false};
    std::thread t([&] { (void)emu.run(pty.master(), stop); });
    gateway::AbilityHandOptions o;
    o.device = pty.slave_path();
    o.stuffing = stuffing;
    gateway::AbilityHandBackend b(o, 0.002);
    bus::Actuation a;
    bus::EncoderSample e;
    std::array<bus::FingerState, 6> st{};
    (void)b.exchange_once();  // warm up
    emu.inject(hand_emulator::Fault::kGarbage, 20);
    emu.inject(hand_emulator::Fault::kBadChecksum, 20);
    emu.inject(hand_emulator::Fault::kSplitFrame, 20);
    const long before = testing::allocations();
    int ok = 0;
    for (int k = 0; k < 300; ++k) {
      a.duty_pct[1] = (k % 20) - 10.0;
      (void)b.send(a);
      ok += b.exchange_once().ok ? 1 : 0;
      if (b.take_encoder(e)) b.refine_states(st);
    }
    const long after = testing::allocations();
    stop.store(true);
    t.join();
    CHECK(after - before == 0);
    CHECK(ok > 250);
  }
}
