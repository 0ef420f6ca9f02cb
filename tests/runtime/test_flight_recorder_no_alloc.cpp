// The flight recorder's per-cycle methods run in every node's loop: they must not allocate.
// Counts every allocation with tests/support/alloc_counter (off under AddressSanitizer).
#include <cstdio>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "alloc_counter.hpp"

#include "digitus/node/flight_recorder.hpp"

using digitus::node::FlightRecorder;
using digitus::node::Hop;

TEST_CASE("mark, lateness, sample_rusage, incident, poll and the dump do not allocate",
          "[flight][realtime]") {
  if (!digitus::testing::allocation_counting_available()) {
    WARN("SKIPPED: allocation counting is off under AddressSanitizer");
    return;
  }
  // The dump goes to a LogSink on a temporary file, as a node's log does (made before the
  // counting starts: its ring is allocated at construction).
  std::FILE* file = std::tmpfile();
  REQUIRE(file);
  digitus::node::LogSink out(fileno(file), std::size_t{1} << 20,
                             digitus::node::LogSink::WhenFull::kDrop, "test-log");
  FlightRecorder r("gateway", 64, 8);
  long before = digitus::testing::allocations();
  for (std::uint64_t k = 0; k < 500; ++k) {  // wraps the ring several times
    r.mark(k, Hop::kTimerWake, 10 * k);
    for (int f = 0; f < 6; ++f) r.mark(k, Hop::kCommandReceived, 10 * k + 1);
    r.lateness(k, -3);
    r.sample_rusage(k);
    if (k == 100 || k == 103) r.incident(k, "deadline index", 10 * k);
    if (k % 100 == 50 || k == 470) r.incident(k, "safe index", 10 * k);  // more dumps
    r.poll(k, nullptr);  // no dump written: the formatting path is the next test
  }
  long after = digitus::testing::allocations();
  CHECK(after == before);
  CHECK(r.dumps() == 7);  // 50, 100 (+103), 150, 250, 350, 450, 470: armed and dumped

  // The dump itself (formatting into the preallocated line, one copy into the sink's ring)
  // does not allocate.
  r.incident(500, "late", 5000);
  for (std::uint64_t k = 500; k <= 510; ++k) r.mark(k, Hop::kStepStart, k);
  before = digitus::testing::allocations();
  for (std::uint64_t k = 500; k <= 510; ++k) r.poll(k, &out);
  after = digitus::testing::allocations();
  CHECK(r.dumps() == 8);
  REQUIRE(out.flush());
  CHECK(::lseek(fileno(file), 0, SEEK_CUR) > 100);  // a line was written
  CHECK(after == before);

  // The counter works (so the checks above can fail).
  const long probe = digitus::testing::allocations();
  digitus::testing::allocate_once();
  CHECK(digitus::testing::allocations() == probe + 1);
  REQUIRE(out.flush());
  std::fclose(file);
}
