// The JSON type registry (digitus-topic's conversions): round trips and clear errors.
#include <catch2/catch.hpp>

#include "digitus/bus/json.hpp"
#include "digitus/common/error.hpp"
#include "samples.hpp"

using namespace digitus::bus;

TEST_CASE("every type round-trips through JSON field by field", "[bus][json]") {
  for (const auto& row : topic_table()) {
    visit_type(row.type, [&](auto tag) {
      using T = decltype(tag);
      const T sent = testing::make_sample<T>(testing::key_count(row.type) - 1, 12345);
      const nlohmann::json j = to_json(sent);
      const T back = from_json<T>(j);
      INFO(row.name << ": " << j.dump());
      CHECK(to_json(back) == j);
      CHECK(j.at("seq") == 12345);
      return 0;
    });
  }
}

TEST_CASE("JSON fields carry the values of the struct", "[bus][json]") {
  const auto j = nlohmann::json::parse(R"({"finger": 3, "tick": 42, "duty_pct": -12.5})");
  const auto m = from_json<MotorCommand>(j);
  CHECK(m.finger == 3);
  CHECK(m.tick == 42);
  CHECK(m.duty_pct == -12.5);
  CHECK(m.controller_id == 0);  // missing fields keep their defaults
}

TEST_CASE("bad JSON names the field and what is allowed", "[bus][json]") {
  using Catch::Matchers::Contains;
  nlohmann::json long_window = {{"setpoints_deg", std::vector<double>(65, 1.0)}};
  CHECK_THROWS_WITH(from_json<TrajectoryWindow>(long_window),
                    Contains("setpoints_deg") && Contains("exceeds its bound 64"));
  CHECK_THROWS_WITH(from_json<MotorCommand>(nlohmann::json{{"finger", 300}}),
                    Contains("finger") && Contains("above the maximum 255"));
  CHECK_THROWS_WITH(from_json<MotorCommand>(nlohmann::json{{"dutyy", 1}}),
                    Contains("unknown field 'dutyy'"));
  CHECK_THROWS_WITH(from_json<NodeStatus>(nlohmann::json{{"node", std::string(32, 'x')}}),
                    Contains("node") && Contains("exceeds its bound 31"));
  CHECK_THROWS_WITH(from_json<Actuation>(nlohmann::json{{"duty_pct", {1, 2}}}),
                    Contains("exactly 6"));
  CHECK_THROWS_AS(from_json<SimClock>(nlohmann::json{{"tick", -1}}), digitus::DataError);
}
