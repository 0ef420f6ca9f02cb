// Bad configuration fails loudly, before any DDS entity exists.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>

#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"

using namespace digitus::bus;
using Catch::Matchers::Contains;

TEST_CASE("vendor names are checked", "[bus][config]") {
  CHECK(parse_vendor("fastdds") == Vendor::kFastDds);
  CHECK(parse_vendor("cyclonedds") == Vendor::kCycloneDds);
  CHECK(parse_vendor("fake") == Vendor::kFake);
  CHECK_THROWS_WITH(parse_vendor("opendds"),
                    Contains("opendds") && Contains("fastdds, cyclonedds, fake"));
}

TEST_CASE("domain ids outside 0..232 are refused", "[bus][config]") {
  ParticipantConfig c;
  c.vendor = Vendor::kFake;
  c.domain_id = 232;
  CHECK_NOTHROW(c.validate());
  c.domain_id = 233;
  CHECK_THROWS_WITH(c.validate(), Contains("233") && Contains("0..232"));
  c.domain_id = -1;
  CHECK_THROWS_AS(c.validate(), digitus::ConfigError);
}

// The shipped Fast DDS profiles (static files users copy) write the participant announcement
// period as a literal; it must stay the one the built-in settings and the board profiles take
// from bus::kFastDdsAnnouncementPeriodNs (docs/realtime.md "Start order and late joiners").
TEST_CASE("the shipped Fast DDS profiles announce at kFastDdsAnnouncementPeriodNs",
          "[bus][config]") {
  for (const char* name : {"fastdds-loopback.xml", "fastdds-multiboard.xml"}) {
    INFO(name);
    std::ifstream in(std::string(DIGITUS_SOURCE_DIR) + "/deploy/dds/" + name);
    REQUIRE(in.good());
    std::stringstream text;
    text << in.rdbuf();
    const std::string xml = text.str();
    const std::regex period(
        R"(<leaseAnnouncement>\s*<sec>(\d+)</sec>\s*<nanosec>(\d+)</nanosec>\s*</leaseAnnouncement>)");
    auto it = std::sregex_iterator(xml.begin(), xml.end(), period);
    REQUIRE(it != std::sregex_iterator());
    const std::int64_t ns = std::stoll((*it)[1]) * 1'000'000'000 + std::stoll((*it)[2]);
    CHECK(ns == kFastDdsAnnouncementPeriodNs);
    CHECK(std::next(it) == std::sregex_iterator());  // one participant profile, one period
  }
}

TEST_CASE("a missing profile file is a FileError naming the file", "[bus][config]") {
  ParticipantConfig c;
  c.vendor = default_vendor();
  c.profile = "/nonexistent/{vendor}-loopback.xml";
  CHECK(c.resolved_profile() ==
        std::string("/nonexistent/") + to_string(c.vendor) + "-loopback.xml");
  CHECK_THROWS_AS(c.validate(), digitus::FileError);
  CHECK_THROWS_WITH(Participant(c), Contains("cannot be opened"));
}

TEST_CASE("QoS values out of range name the field", "[bus][config]") {
  Qos q;
  q.depth = 0;
  CHECK_THROWS_WITH(q.validate("writer of 'x'"), Contains("depth") && Contains("writer of 'x'"));
  q = Qos{};
  q.lease_ns = 1;
  CHECK_THROWS_WITH(q.validate("w"), Contains("lease_ns"));
  ParticipantConfig c;
  c.vendor = Vendor::kFake;
  Participant p(c);
  WriterOptions o;
  o.qos = Qos{};
  o.qos->deadline_ns = -5;
  CHECK_THROWS_AS(Writer<FingerState>(p, o), digitus::ConfigError);
}

TEST_CASE("environment selects vendor, domain and profile", "[bus][config]") {
  ParticipantConfig c;
  setenv("DIGITUS_DDS", "fake", 1);
  setenv("DIGITUS_DDS_DOMAIN", "17", 1);
  setenv("DIGITUS_DDS_PROFILE", "/x/{vendor}.xml", 1);
  c.apply_environment();
  CHECK(c.vendor == Vendor::kFake);
  CHECK(c.domain_id == 17);
  CHECK(c.resolved_profile() == "/x/fake.xml");
  setenv("DIGITUS_DDS_DOMAIN", "seven", 1);
  CHECK_THROWS_AS(c.apply_environment(), digitus::ConfigError);
  unsetenv("DIGITUS_DDS");
  unsetenv("DIGITUS_DDS_DOMAIN");
  unsetenv("DIGITUS_DDS_PROFILE");
}

TEST_CASE("the topic table has one row per type with its key", "[bus][config]") {
  for (std::size_t i = 0; i < kTypeCount; ++i) {
    const auto& row = topic_table()[i];
    CHECK(static_cast<std::size_t>(row.type) == i);
    CHECK(find_topic(row.name) == row.type);
    CHECK_NOTHROW(row.qos.validate(std::string(row.name)));
  }
  CHECK(topic_info(TypeId::kFingerState).keyed);
  CHECK_FALSE(topic_info(TypeId::kActuation).keyed);
  CHECK_FALSE(find_topic("no/such").has_value());
}

TEST_CASE("intent/grasp: exclusive, lease and deadline in the table, so every reader fails over",
          "[bus][config]") {
  const Qos& q = topic_info(TypeId::kGraspIntent).qos;
  CHECK(q.ownership == Ownership::kExclusive);
  CHECK(q.reliability == Reliability::kReliable);
  CHECK(q.durability == Durability::kTransientLocal);
  CHECK(q.lease_ns == 200 * kMs);
  CHECK(q.deadline_ns == 150 * kMs);  // Fast DDS hands ownership over at a missed deadline
  CHECK(q.deadline_ns == kGraspDeadlineNs);
  CHECK(q.lease_ns == kGraspLeaseNs);
  // The classifier writes every window increment (50 ms at 20 Hz): three per deadline.
  CHECK(q.deadline_ns >= 3 * 50 * kMs);
  // A writer and a reader with the table's QoS match; a writer offering no deadline does not
  // match the table's reader (a classifier must keep publishing).
  CHECK(std::string(incompatible_policy(q, q)).empty());
  Qos no_deadline = q;
  no_deadline.deadline_ns = kInfinite;
  CHECK(std::string(incompatible_policy(no_deadline, q)) == "DEADLINE");
  CHECK(to_string(q).find("deadline 150 ms") != std::string::npos);
}
