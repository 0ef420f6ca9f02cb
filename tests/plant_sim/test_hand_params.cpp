// Hand parameter file: the shipped YAML equals the embedded defaults; bad input names the key.
#include <catch2/catch.hpp>

#include "digitus/common/error.hpp"
#include "digitus/plant_sim/params.hpp"

using namespace digitus::plant_sim;
using Catch::Matchers::Contains;

TEST_CASE("the shipped hand_default.yaml equals the embedded defaults", "[plant][params]") {
  const auto file = load_hand_params(DIGITUS_SOURCE_DIR "/plant_sim/config/hand_default.yaml");
  const auto def = default_hand_params();
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    CAPTURE(kFingerNames[i]);
    CHECK(file.fingers[i] == def.fingers[i]);
  }
  CHECK(file == def);
  CHECK_NOTHROW(def.validate());
}

TEST_CASE("to_yaml reads back to the same parameters", "[plant][params]") {
  auto p = default_hand_params();
  p.posture = Posture::kPalmDown;
  p.battery_v = 6.0;
  for (auto& f : p.fingers) {
    f.battery_v = 6.0;  // the loader copies the hand-wide supply
  }
  p.fingers[3].mass_kg = 0.0123456789;
  const auto back = parse_hand_params(to_yaml(p));
  CHECK(back == p);
  CHECK(back.fingers[3].battery_v == 6.0);  // hand-wide supply reaches every finger
}

TEST_CASE("a partial file overrides only its keys", "[plant][params]") {
  const auto p = parse_hand_params("posture: palm_up\nfingers:\n  ring:\n    max_deg: 95\n");
  auto expected = default_hand_params();
  expected.posture = Posture::kPalmUp;
  expected.fingers[3].max_deg = 95.0;
  CHECK(p == expected);
  CHECK(parse_hand_params("") == default_hand_params());
}

TEST_CASE("YAML errors name the file, line and key and what is allowed", "[plant][params]") {
  SECTION("unknown finger key") {
    CHECK_THROWS_AS(parse_hand_params("fingers:\n  index:\n    mass_kgg: 1\n", "h.yaml"),
                    digitus::ConfigError);
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  index:\n    mass_kgg: 1\n", "h.yaml"),
                      Contains("h.yaml:3") && Contains("fingers.index.mass_kgg") &&
                          Contains("allowed") && Contains("mass_kg,"));
  }
  SECTION("unknown top-level key") {
    CHECK_THROWS_WITH(parse_hand_params("battery: 7\n", "h.yaml"),
                      Contains("h.yaml:1") && Contains("battery") && Contains("battery_v"));
  }
  SECTION("out of range") {
    CHECK_THROWS_WITH(parse_hand_params("\nbattery_v: 100\n", "h.yaml"),
                      Contains("h.yaml:2") && Contains("battery_v") && Contains("[1, 48]"));
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  little:\n    gear_efficiency: 1.5\n"),
                      Contains("fingers.little.gear_efficiency") && Contains("[0.05, 1]"));
    CHECK_THROWS_WITH(parse_hand_params("step_s: 0.01\n"),
                      Contains("step_s") && Contains("[1e-06, 0.001]"));
  }
  SECTION("wrong type") {
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  ring:\n    mass_kg: heavy\n"),
                      Contains("fingers.ring.mass_kg") && Contains("number"));
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  ring:\n    counts_per_turn: 2.5\n"),
                      Contains("fingers.ring.counts_per_turn") && Contains("integer"));
  }
  SECTION("unknown finger, posture, motion") {
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  pinky: {}\n"),
                      Contains("pinky") && Contains("little"));
    CHECK_THROWS_WITH(parse_hand_params("posture: sideways\n"),
                      Contains("sideways") && Contains("palm_perpendicular"));
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  thumb:\n    motion: twist\n"),
                      Contains("twist") && Contains("abduction"));
  }
  SECTION("cross-field checks") {
    CHECK_THROWS_WITH(
        parse_hand_params("fingers:\n  middle:\n    static_nm: 0.01\n    coulomb_nm: 0.05\n"),
        Contains("fingers.middle.static_nm") && Contains("coulomb_nm"));
    CHECK_THROWS_WITH(parse_hand_params("fingers:\n  middle:\n    min_deg: 50\n    max_deg: 40\n"),
                      Contains("fingers.middle.max_deg"));
  }
  SECTION("syntax error and missing file") {
    CHECK_THROWS_AS(parse_hand_params("fingers: [1, 2\n"), digitus::FileError);
    CHECK_THROWS_AS(load_hand_params("/nonexistent/hand.yaml"), digitus::FileError);
    CHECK_THROWS_WITH(load_hand_params("/nonexistent/hand.yaml"),
                      Contains("/nonexistent/hand.yaml"));
  }
}

TEST_CASE("validate() names the struct field", "[plant][params]") {
  FingerParams p;
  p.resistance_ohm = -1.0;
  CHECK_THROWS_WITH(p.validate(), Contains("resistance_ohm") && Contains("[0.1, 100]"));
  p = FingerParams{};
  p.inductance_h = std::nan("");
  CHECK_THROWS_WITH(p.validate(), Contains("inductance_h"));
  HandParams h = default_hand_params();
  h.fingers[4].counts_per_turn = 0;
  CHECK_THROWS_WITH(h.validate(), Contains("fingers.little.counts_per_turn"));
}
