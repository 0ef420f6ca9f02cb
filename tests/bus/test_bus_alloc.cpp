// The per-cycle path of the bus API allocates nothing: write(), the DDS-side hand-off and
// the loop-side take_new()/latest()/take() (on the fake backend; the vendors' internals are
// outside this guarantee, see docs/bus.md). Counts every allocation in this test binary (tests/support).
#include <catch2/catch.hpp>

#include <new>

#include "alloc_counter.hpp"

#include "digitus/bus/participant.hpp"
#include "samples.hpp"


using namespace digitus::bus;

TEST_CASE("write, hand-off and take allocate nothing per cycle", "[bus][alloc]") {
  ParticipantConfig c;
  c.vendor = Vendor::kFake;
  c.domain_id = 9;
  Participant p(c);
  Trigger trigger;
  Writer<TrajectoryWindow> w(p);
  ReaderOptions<TrajectoryWindow> o;
  o.queue_depth = 8;
  o.trigger = &trigger;
  std::uint64_t seen = 0;
  o.on_sample = [&seen](const TrajectoryWindow& m) { seen = m.tick; };
  Reader<TrajectoryWindow> r(p, o);
  auto msg = testing::make_sample<TrajectoryWindow>(2, 1);
  TrajectoryWindow got;
  const long before = digitus::testing::allocations();
  for (std::uint64_t k = 1; k <= 1000; ++k) {
    msg.tick = k;
    REQUIRE(w.write(msg) == WriteStatus::kOk);
    REQUIRE(r.take_new(got));
    REQUIRE(r.take(got));
    REQUIRE(trigger.wait_for(std::chrono::milliseconds(1), [&] { return got.tick == k; }));
  }
  const long after = digitus::testing::allocations();
  CHECK(seen == 1000);
  if (!digitus::testing::allocation_counting_available()) {
    WARN("allocation counting is off under AddressSanitizer: only the hand-off runs");
    return;
  }
  ::operator delete(::operator new(8));  // the counter itself works (so this test can fail)
  CHECK(digitus::testing::allocations() == after + 1);
  CHECK(after - before == 0);
  CHECK(got.setpoints_deg.size == kMaxWindow);
}
