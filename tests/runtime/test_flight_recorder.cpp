// The flight recorder (nodes/runtime/flight_recorder.hpp): ring wrap, last value and count per
// hop, the dump `after` ticks after an incident, merging, the dump budget, and the dump line as
// JSON holding exactly the ticks and figures the test recorded.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "digitus/common/error.hpp"
#include "digitus/node/flight_recorder.hpp"
#include "log_capture.hpp"

using digitus::node::FlightRecorder;
using digitus::node::FlightRecorderOptions;
using digitus::node::Hop;
using nlohmann::json;

namespace {

using Capture = digitus::test::LogCapture;

// The dump-budget tests' recorder: a small ring, dumps 2 ticks after the incident.
FlightRecorderOptions budget(std::size_t max_dumps, std::uint64_t refill_ticks) {
  FlightRecorderOptions o;
  o.capacity = 32;
  o.after = 2;
  o.max_dumps = max_dumps;
  o.refill_ticks = refill_ticks;  // 0: no refill, max_dumps per run
  return o;
}

const std::string kPrefix = "flight: ";

json parse_dump(const std::string& line) {
  REQUIRE(line.rfind(kPrefix, 0) == 0);
  return json::parse(line.substr(kPrefix.size()));
}

std::vector<std::uint64_t> ticks_of(const json& d) {
  std::vector<std::uint64_t> out;
  for (const auto& t : d.at("ticks")) out.push_back(t.at("tick").get<std::uint64_t>());
  return out;
}

std::vector<std::uint64_t> range(std::uint64_t a, std::uint64_t b) {
  std::vector<std::uint64_t> out;
  for (std::uint64_t k = a; k <= b; ++k) out.push_back(k);
  return out;
}

}  // namespace

TEST_CASE("hop names are snake_case, distinct and round-trip", "[flight]") {
  CHECK(std::string(to_string(Hop::kEncoderWritten)) == "encoder_written");
  CHECK(std::string(to_string(Hop::kCommandReceived)) == "command_received");
  CHECK(std::string(to_string(Hop::kTimerWake)) == "timer_wake");
  for (std::size_t i = 0; i < digitus::node::kHopCount; ++i) {
    const Hop h = static_cast<Hop>(i);
    Hop back = Hop::kTimerWake;
    REQUIRE(digitus::node::hop_from_string(to_string(h), back));
    CHECK(back == h);
    for (std::size_t j = 0; j < i; ++j) {
      CHECK(std::string(to_string(h)) != to_string(static_cast<Hop>(j)));
    }
  }
  Hop h;
  CHECK_FALSE(digitus::node::hop_from_string("nope", h));
  CHECK(std::string(to_string(static_cast<Hop>(200))) == "unknown");
}

TEST_CASE("bad sizes are configuration errors", "[flight]") {
  CHECK_THROWS_AS(FlightRecorder("x", 1, 0), digitus::ConfigError);
  CHECK_THROWS_AS(FlightRecorder("x", 8, 8), digitus::ConfigError);
  FlightRecorder ok("x", 8, 2);
  CHECK(ok.options().before == 5);  // capacity - after - 1: what the ring still holds
}

TEST_CASE("the ring wraps: a dump holds only the ticks still in it", "[flight]") {
  Capture cap;
  FlightRecorderOptions o;
  o.capacity = 8;
  o.after = 2;
  o.before = 100;  // clamped to 5
  FlightRecorder r("plant", o);
  for (std::uint64_t k = 0; k < 20; ++k) {
    r.mark(k, Hop::kTimerWake, 1000 * k + 7);
    if (k == 15) r.incident(k, "late", 1000 * k);
    r.poll(k, &cap.sink);
  }
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  const json d = parse_dump(lines[0]);
  CHECK(ticks_of(d) == range(10, 17));
  for (const auto& t : d["ticks"]) {
    CHECK(t["timer_wake"].get<std::uint64_t>() == 1000 * t["tick"].get<std::uint64_t>() + 7);
  }
}

TEST_CASE("a slot reused by a newer tick is reset - a mark for an older tick is dropped",
          "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", 4, 1);
  r.mark(1, Hop::kEncoderReceived, 100);
  r.mark(5, Hop::kStateWritten, 500);     // same slot as tick 1: reset
  r.mark(1, Hop::kCommandReceived, 150);  // tick 1 left the ring
  CHECK(r.dropped_marks() == 1);
  r.incident(5, "deadline index", 500);
  r.flush(&cap.sink);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  const json d = parse_dump(lines[0]);
  REQUIRE(ticks_of(d) == std::vector<std::uint64_t>{5});
  CHECK(d["ticks"][0]["state_written"] == 500);
  CHECK_FALSE(d["ticks"][0].contains("encoder_received"));
  CHECK_FALSE(d["ticks"][0].contains("command_received"));
}

TEST_CASE("a tick sequence that restarts from 0 takes the ring over", "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", 8, 2);
  for (std::uint64_t k = 1000; k < 1100; ++k) r.mark(k, Hop::kStateWritten, k);
  r.mark(1099 - 8, Hop::kStateWritten, 1);  // one ring late: dropped
  CHECK(r.dropped_marks() == 1);
  for (std::uint64_t k = 0; k <= 6; ++k) {  // the plant restarted: ticks from 0
    r.mark(k, Hop::kStateWritten, 5000 + k);
    if (k == 3) r.incident(k, "safe index", 0);
    r.poll(k, &cap.sink);
  }
  CHECK(r.dropped_marks() == 1);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  const json d = parse_dump(lines[0]);
  CHECK(ticks_of(d) == range(0, 5));  // before = 5: from tick 0 (3 - 5 < 0), to 3 + 2
  CHECK(d["ticks"][0]["state_written"] == 5000);
}

TEST_CASE("a hop seen several times in a tick keeps the last time and counts", "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", 16, 2);
  for (std::uint64_t f = 0; f < 6; ++f) r.mark(3, Hop::kCommandReceived, 1000 + 10 * f);
  r.mark(3, Hop::kStateWritten, 900);
  r.incident(3, "deadline index", 1200);
  r.flush(&cap.sink);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  const json t = parse_dump(lines[0])["ticks"][0];
  CHECK(t["command_received"] == 1050);
  CHECK(t["command_received_n"] == 6);
  CHECK(t["state_written"] == 900);
  CHECK_FALSE(t.contains("state_written_n"));  // once: no count field
}

TEST_CASE("the dump comes `after` ticks after the incident, not before", "[flight]") {
  Capture cap;
  FlightRecorder r("finger", 64, 4);
  for (std::uint64_t k = 0; k <= 20; ++k) {
    r.mark(k, Hop::kStepStart, 10 * k);
    if (k == 10) r.incident(10, "deadline index", 100);
    r.poll(k, &cap.sink);
    if (k < 14) {
      CHECK(cap.lines().empty());
      CHECK(r.armed() == (k >= 10));
    }
  }
  CHECK_FALSE(r.armed());
  CHECK(r.dumps() == 1);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  const json d = parse_dump(lines[0]);
  // before = min(64, 64 - 4 - 1) = 59 > 10: from tick 0 up to the poll at 10 + 4.
  CHECK(ticks_of(d) == range(0, 14));
  CHECK(d["incident"]["tick"] == 10);
  CHECK(d["incident"]["cause"] == "deadline index");
  CHECK(d["incident"]["t_ns"] == 100);
  CHECK(d["incident"]["count"] == 1);
}

TEST_CASE("incidents within the window merge into one dump - later ones get their own", "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", 64, 4);
  for (std::uint64_t k = 0; k <= 40; ++k) {
    r.mark(k, Hop::kStateWritten, k);
    if (k == 10 || k == 12) r.incident(k, "deadline index", k);
    if (k == 13) r.incident(k, "safe index", k);
    if (k == 30) r.incident(k, "deadline thumb", k);
    r.poll(k, &cap.sink);
  }
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 2);
  const json a = parse_dump(lines[0]), b = parse_dump(lines[1]);
  CHECK(a["incident"]["tick"] == 10);
  CHECK(a["incident"]["last_tick"] == 13);
  CHECK(a["incident"]["count"] == 3);
  REQUIRE(a["incident"]["causes"].size() == 2);
  CHECK(a["incident"]["causes"][0] == json{{"cause", "deadline index"}, {"count", 2}});
  CHECK(a["incident"]["causes"][1] == json{{"cause", "safe index"}, {"count", 1}});
  CHECK(a["ticks"].back()["tick"] == 14);
  CHECK(b["incident"]["tick"] == 30);
  CHECK(b["incident"]["count"] == 1);
  CHECK(b["incident"]["dump"] == 2);
  CHECK(ticks_of(b) == range(0, 34));  // before 59 reaches back past tick 0
}

TEST_CASE("an incident past the armed window before its dump is queued, not lost", "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", 64, 4);
  for (std::uint64_t k = 0; k <= 16; ++k) r.mark(k, Hop::kStateWritten, k);
  r.incident(10, "a", 1);
  r.incident(16, "b", 2);  // the node has not polled since tick 10
  r.poll(16, &cap.sink);   // dumps the first; the second becomes armed
  CHECK(cap.lines().size() == 1);
  CHECK(r.armed());
  r.flush(&cap.sink);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 2);
  CHECK(parse_dump(lines[0])["incident"]["cause"] == "a");
  CHECK(parse_dump(lines[0])["ticks"].back()["tick"] == 14);
  CHECK(parse_dump(lines[1])["incident"]["cause"] == "b");
  CHECK(parse_dump(lines[1])["ticks"].back()["tick"] == 16);  // flush: up to the newest tick
}

TEST_CASE("a storm is capped at max_dumps, the rest counted", "[flight]") {
  Capture cap;
  FlightRecorder r("finger", budget(3, 0));
  for (std::uint64_t k = 0; k < 100; ++k) {
    r.mark(k, Hop::kStepEnd, k);
    if (k % 10 == 0) r.incident(k, "late", k);  // 10 incidents, far apart
    r.poll(k, &cap.sink);
  }
  CHECK(r.dumps() == 3);
  CHECK(r.suppressed() == 7);
  r.flush(&cap.sink);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 4);
  for (int i = 0; i < 3; ++i) CHECK(parse_dump(lines[i])["incident"]["tick"] == 10 * i);
  const json s = parse_dump(lines[3]);
  CHECK(s["suppressed"] == 7);
  CHECK(s["node"] == "finger");
  CHECK_FALSE(s.contains("ticks"));
}

TEST_CASE("the dump budget refills one dump per refill_ticks, and does not save up", "[flight]") {
  Capture cap;
  FlightRecorder r("controllers", budget(2, 50));
  // An incident every 10 ticks for 300 ticks, then quiet, then three more at 1000, 1010, 1020.
  for (std::uint64_t k = 0; k <= 1100; ++k) {
    r.mark(k, Hop::kStepEnd, k);
    if ((k < 300 && k % 10 == 0) || k == 1000 || k == 1010 || k == 1020) r.incident(k, "late", k);
    r.poll(k, &cap.sink);
  }
  r.flush(&cap.sink);
  // Two in a row (0, 10), then one each time 50 more ticks have passed (50, 100, ... 250);
  // the 700 quiet ticks refill the bucket to its size, 2, not more: 1000 and 1010, not 1020.
  const std::vector<int> want = {0, 10, 50, 100, 150, 200, 250, 1000, 1010};
  const auto lines = cap.lines();
  REQUIRE(lines.size() == want.size() + 1);
  for (std::size_t i = 0; i < want.size(); ++i)
    CHECK(parse_dump(lines[i])["incident"]["tick"] == want[i]);
  CHECK(r.dumps() == want.size());
  CHECK(r.suppressed() == 33 - want.size());
  CHECK(parse_dump(lines.back())["suppressed"] == 33 - want.size());
}

TEST_CASE("ticks that restart from 0 restart the dump budget's refill count", "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", budget(1, 100));
  for (std::uint64_t k = 5000; k < 5010; ++k) r.mark(k, Hop::kStepEnd, k);
  r.incident(5000, "late", 5000);  // uses the one dump
  r.poll(5009, &cap.sink);
  // The plant restarts: ticks count from 0 again. Tick 50 is not 100 ticks after anything.
  for (std::uint64_t k = 0; k <= 200; ++k) {
    r.mark(k, Hop::kStepEnd, k);
    if (k == 50 || k == 120 || k == 160) r.incident(k, "late", k);
    r.poll(k, &cap.sink);
  }
  // 50 restarts the count and is suppressed; 120 is 70 ticks after it (suppressed); 160 is
  // 110 after it: a refill, dumped.
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 2);
  CHECK(parse_dump(lines[0])["incident"]["tick"] == 5000);
  CHECK(parse_dump(lines[1])["incident"]["tick"] == 160);
  CHECK(r.suppressed() == 2);
}

TEST_CASE("the dump is one JSON line with exactly the recorded ticks and figures", "[flight]") {
  Capture cap;
  FlightRecorder r("controllers", 256, 32);  // before = 64
  for (std::uint64_t k = 0; k <= 140; ++k) {
    if (k == 40) continue;  // nothing seen that tick
    const std::uint64_t t0 = 1'000'000'000ull + 10'000'000ull * k;
    r.mark(k, Hop::kStateReceived, t0 + 100);
    r.mark(k, Hop::kStepStart, t0 + 200);
    r.mark(k, Hop::kStepEnd, t0 + 300);
    r.mark(k, Hop::kCommandWritten, t0 + 400);
    digitus::node::RusageDelta d;
    d.nivcsw = k % 3;
    d.nvcsw = 1;
    d.minflt = k % 2;
    d.majflt = 0;
    d.cpu_ns = 12'345 + k * 1000;  // 12.3 us + k us
    r.record_rusage(k, d, t0 + 500);
    r.lateness(k, static_cast<std::int64_t>(k) - 50);
    if (k == 100) r.incident(k, "deadline \"index\"\n", t0 + 250);  // escaped on the way in
    r.poll(k, &cap.sink);
  }
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].size() < 64 * 1024);
  const json d = parse_dump(lines[0]);
  CHECK(d["node"] == "controllers");
  CHECK(d["pid"].get<long>() > 0);
  CHECK(d["incident"]["cause"] == "deadline _index__");
  CHECK_FALSE(d.contains("truncated"));
  auto expected = range(36, 132);
  expected.erase(std::find(expected.begin(), expected.end(), 40));
  REQUIRE(ticks_of(d) == expected);
  for (const auto& t : d["ticks"]) {
    const auto k = t["tick"].get<std::uint64_t>();
    const std::uint64_t t0 = 1'000'000'000ull + 10'000'000ull * k;
    CHECK(t["state_received"] == t0 + 100);
    CHECK(t["step_start"] == t0 + 200);
    CHECK(t["step_end"] == t0 + 300);
    CHECK(t["command_written"] == t0 + 400);
    CHECK_FALSE(t.contains("encoder_written"));
    CHECK(t["nivcsw"] == k % 3);
    CHECK(t["nvcsw"] == 1);
    CHECK(t["minflt"] == k % 2);
    CHECK(t["majflt"] == 0);
    CHECK(t["cpu_us"].get<double>() == Approx(static_cast<double>((12'345 + k * 1000) / 100) / 10));
    CHECK(t["ru_ns"] == t0 + 500);
    CHECK(t["late_ns"] == static_cast<std::int64_t>(k) - 50);
  }
}

TEST_CASE("a dump too long for the line keeps the ticks nearest the incident", "[flight]") {
  Capture cap;
  FlightRecorder r("gateway", 256, 32);
  const std::uint64_t big = 1'000'000'000'000'000'000ull;  // 19 digits: long numbers
  for (std::uint64_t k = 0; k <= 140; ++k) {
    for (std::size_t h = 0; h < digitus::node::kHopCount; ++h) {
      for (int n = 0; n < 12; ++n) r.mark(k, static_cast<Hop>(h), big + k);
    }
    r.record_rusage(k, {1000, 1000, 1000, 1000, 999'999'999}, big);
    r.lateness(k, -999'999'999);
    if (k == 100) r.incident(k, "deadline index", big);
    r.poll(k, &cap.sink);
  }
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].size() < FlightRecorder::kLineBytes);
  const json d = parse_dump(lines[0]);
  const auto ticks = ticks_of(d);
  // All of the window would be ~97 ticks of ~1 KB: the start is cut, the incident and the
  // ticks after it stay, contiguous.
  REQUIRE_FALSE(ticks.empty());
  CHECK(ticks.front() > 36);
  CHECK(ticks.front() <= 100);
  CHECK(ticks.back() == 132);
  CHECK(ticks == range(ticks.front(), 132));
  CHECK(d["ticks"][0]["command_received_n"] == 12);
}

TEST_CASE("the node name is cut to 31 characters and made JSON-safe", "[flight]") {
  Capture cap;
  FlightRecorder r(std::string("a\"b\\c") + std::string(40, 'x'), 8, 1);
  r.incident(0, nullptr, 0);
  r.flush(&cap.sink);
  const auto lines = cap.lines();
  REQUIRE(lines.size() == 1);
  const json d = parse_dump(lines[0]);
  CHECK(d["node"] == "a_b_c" + std::string(26, 'x'));
  CHECK(d["incident"]["cause"] == "?");
  CHECK(d["ticks"].empty());
}

TEST_CASE("sample_rusage stores deltas that add up to the process's own figures", "[flight]") {
  Capture cap;
  FlightRecorder r("x", 16, 2);
  r.sample_rusage(0);
  volatile double sink = 0;  // burn some CPU between samples
  for (int i = 0; i < 2'000'000; ++i) sink = sink + i * 1e-9;
  r.sample_rusage(1);
  r.incident(1, "test", 0);
  r.flush(&cap.sink);
  const json d = parse_dump(cap.lines().at(0));
  REQUIRE(ticks_of(d) == std::vector<std::uint64_t>{0, 1});
  for (const auto& t : d["ticks"]) {
    for (const char* k : {"nivcsw", "nvcsw", "minflt", "majflt", "cpu_us", "ru_ns"}) {
      CHECK(t.contains(k));
    }
  }
  CHECK(d["ticks"][1]["cpu_us"].get<double>() > 0);  // the loop above took CPU
  CHECK(d["ticks"][1]["ru_ns"].get<std::uint64_t>() > d["ticks"][0]["ru_ns"].get<std::uint64_t>());
}
