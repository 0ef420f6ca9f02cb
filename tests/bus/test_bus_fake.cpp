// Node-logic-facing behaviour of the bus API, on the in-process fake backend.
#include <catch2/catch.hpp>

#include <thread>

#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "samples.hpp"

using namespace digitus::bus;

namespace {
ParticipantConfig fake(int domain) {
  ParticipantConfig c;
  c.vendor = Vendor::kFake;
  c.domain_id = domain;
  return c;
}
}  // namespace

TEST_CASE("fake: a written sample reaches latest() and take_new() once", "[bus][fake]") {
  Participant p(fake(1));
  Writer<FingerState> w(p);
  Reader<FingerState> r(p);
  FingerState got;
  CHECK_FALSE(r.latest(got));
  const auto sent = testing::make_sample<FingerState>(2, 7);
  REQUIRE(w.write(sent) == WriteStatus::kOk);
  REQUIRE(r.take_new(got));
  CHECK(got.finger == 2);
  CHECK(got.tick == 7);
  CHECK(got.position_deg == sent.position_deg);
  CHECK_FALSE(r.take_new(got));  // nothing new
  REQUIRE(r.latest(got));        // but the latest value stays
  CHECK(got.tick == 7);
}

TEST_CASE("fake: the bounded queue keeps order and counts what it drops", "[bus][fake]") {
  Participant p(fake(2));
  Writer<MotorCommand> w(p);
  ReaderOptions<MotorCommand> o;
  o.queue_depth = 3;
  Reader<MotorCommand> r(p, o);
  for (std::uint64_t s = 1; s <= 5; ++s)
    REQUIRE(w.write(testing::make_sample<MotorCommand>(0, s)) == WriteStatus::kOk);
  MotorCommand m;
  std::vector<std::uint64_t> ticks;
  while (r.take(m)) ticks.push_back(m.tick);
  CHECK(ticks == std::vector<std::uint64_t>{1, 2, 3});
  CHECK(r.dropped() == 2);
  CHECK(r.received() == 5);
}

TEST_CASE("fake: a sequence over its bound is refused, not truncated", "[bus][fake]") {
  Participant p(fake(3));
  Writer<TrajectoryWindow> w(p);
  Reader<TrajectoryWindow> r(p);
  auto m = testing::make_sample<TrajectoryWindow>(1, 1);
  m.setpoints_deg.size = kMaxWindow + 1;
  CHECK(w.write(m) == WriteStatus::kTooLong);
  CHECK(r.received() == 0);
  m.setpoints_deg.size = kMaxWindow;  // exactly the bound is fine
  CHECK(w.write(m) == WriteStatus::kOk);
  CHECK(r.received() == 1);
  Bounded<double, 2> b;
  CHECK(b.push_back(1.0));
  CHECK(b.push_back(2.0));
  CHECK_FALSE(b.push_back(3.0));
  FixedString<4> s;
  CHECK(s.assign("abcd"));
  CHECK_FALSE(s.assign("abcde"));
  CHECK(s.view() == "abcd");
}

TEST_CASE("fake: matching and incompatible QoS are reported on both sides", "[bus][fake]") {
  Participant p(fake(4));
  std::vector<StatusEvent> writer_events;
  WriterOptions wo;  // finger/state default: best effort
  wo.on_status = [&](const StatusEvent& e) { writer_events.push_back(e); };
  Writer<FingerState> w(p, wo);
  Reader<FingerState> ok_reader(p);
  CHECK(w.status().matched() == 1);
  CHECK(ok_reader.status().matched() == 1);

  ReaderOptions<FingerState> ro;
  Qos reliable = topic_info(TypeId::kFingerState).qos;
  reliable.reliability = Reliability::kReliable;
  ro.qos = reliable;
  Reader<FingerState> bad_reader(p, ro);
  CHECK(bad_reader.status().count(StatusKind::kRequestedIncompatibleQos) == 1);
  CHECK(w.status().count(StatusKind::kOfferedIncompatibleQos) == 1);
  REQUIRE_FALSE(writer_events.empty());
  CHECK(std::string(writer_events.back().policy) == "RELIABILITY");
  REQUIRE(w.write(testing::make_sample<FingerState>(0, 1)) == WriteStatus::kOk);
  CHECK(ok_reader.received() == 1);
  CHECK(bad_reader.received() == 0);  // incompatible: never delivered
}

TEST_CASE("request-offered rules name the violated policy", "[bus][qos]") {
  Qos o, r;
  CHECK(std::string(incompatible_policy(o, r)).empty());
  r.reliability = Reliability::kReliable;
  CHECK(std::string(incompatible_policy(o, r)) == "RELIABILITY");
  o.reliability = Reliability::kReliable;
  r.durability = Durability::kTransientLocal;
  CHECK(std::string(incompatible_policy(o, r)) == "DURABILITY");
  o.durability = Durability::kTransientLocal;
  r.deadline_ns = 20 * kMs;  // offered infinite > requested 20 ms
  CHECK(std::string(incompatible_policy(o, r)) == "DEADLINE");
  o.deadline_ns = 10 * kMs;
  CHECK(std::string(incompatible_policy(o, r)).empty());
  r.lease_ns = 100 * kMs;
  o.lease_ns = 200 * kMs;
  CHECK(std::string(incompatible_policy(o, r)) == "LIVELINESS");
  o.lease_ns = 100 * kMs;
  r.ownership = Ownership::kExclusive;
  CHECK(std::string(incompatible_policy(o, r)) == "OWNERSHIP");
}

TEST_CASE("fake: domains are isolated and topics keep one type", "[bus][fake]") {
  Participant a(fake(5)), b(fake(6));
  Writer<SimClock> w(a);
  Reader<SimClock> r(b);
  REQUIRE(w.write(testing::make_sample<SimClock>(0, 1)) == WriteStatus::kOk);
  CHECK(r.received() == 0);
  WriterOptions o;
  o.topic = "sim/clock";
  CHECK_THROWS_AS(Writer<FingerState>(a, o), digitus::ConfigError);
}

TEST_CASE("a reply written from on_sample reaches the other side (ping-pong)", "[bus][fake]") {
  Participant p(fake(7));
  Writer<FingerState> ping(p, WriterOptions{std::nullopt, "ping", {}});
  Writer<FingerState> pong(p, WriterOptions{std::nullopt, "pong", {}});
  ReaderOptions<FingerState> echo;
  echo.topic = "ping";
  echo.on_sample = [&](const FingerState& m) { (void)pong.write(m); };
  Reader<FingerState> echo_reader(p, echo);
  ReaderOptions<FingerState> back;
  back.topic = "pong";
  Reader<FingerState> back_reader(p, back);
  REQUIRE(ping.write(testing::make_sample<FingerState>(4, 9)) == WriteStatus::kOk);
  FingerState got;
  REQUIRE(back_reader.take_new(got));
  CHECK(got.finger == 4);
  CHECK(got.tick == 9);
}

TEST_CASE("Trigger wakes a waiting loop when state and window for tick k are in", "[bus]") {
  Participant p(fake(8));
  Trigger trigger;
  ReaderOptions<FingerState> so;
  so.trigger = &trigger;
  ReaderOptions<TrajectoryWindow> wo;
  wo.trigger = &trigger;
  Reader<FingerState> state(p, so);
  Reader<TrajectoryWindow> window(p, wo);
  Writer<FingerState> ws(p);
  Writer<TrajectoryWindow> ww(p);
  const std::uint64_t k = 5;
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)ws.write(testing::make_sample<FingerState>(0, k));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)ww.write(testing::make_sample<TrajectoryWindow>(0, k));
  });
  FingerState s;
  TrajectoryWindow w;
  bool have_s = false, have_w = false;
  const bool ok = trigger.wait_for(std::chrono::seconds(5), [&] {
    if (state.take_new(s)) have_s = s.tick == k;
    if (window.take_new(w)) have_w = w.tick == k;
    return have_s && have_w;
  });
  producer.join();
  CHECK(ok);
  CHECK(s.tick == k);
  CHECK(w.tick == k);
  // And it gives up at the deadline when nothing comes.
  CHECK_FALSE(trigger.wait_for(std::chrono::milliseconds(10), [] { return false; }));
}

TEST_CASE("LatestValue never tears a sample under a concurrent producer", "[bus]") {
  struct Big {
    std::array<std::uint64_t, 64> v{};
  };
  LatestValue<Big> lv;
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    Big b;
    for (std::uint64_t i = 1; !stop; ++i) {
      b.v.fill(i);
      lv.publish(b);
    }
  });
  Big got;
  int torn = 0, reads = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  while (std::chrono::steady_clock::now() < end) {
    if (!lv.take_new(got)) continue;
    ++reads;
    for (auto x : got.v) torn += x != got.v[0];
  }
  stop = true;
  producer.join();
  CHECK(reads > 0);
  CHECK(torn == 0);
}
