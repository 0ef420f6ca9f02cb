#include <catch2/catch.hpp>

#include "digitus/common/error.hpp"
#include "digitus/intent/grasp_map.hpp"

using namespace digitus::intent;
using Catch::Matchers::Contains;

TEST_CASE("the shipped gesture -> grasp map loads and matches the built-in default", "[grasp]") {
  const auto m =
      GraspMap::load(std::string(DIGITUS_SOURCE_DIR) + "/intent/config/gesture_grasp_map.yaml");
  const auto d = GraspMap::uci_default();
  REQUIRE(m.entries().size() == d.entries().size());
  for (const auto& e : d.entries()) {
    REQUIRE(m.grasp_for(e.label).has_value());
    CHECK(*m.grasp_for(e.label) == e.grasp);
  }
  CHECK(m.rest_label() == 1);
  CHECK(*m.grasp_for(1) == Grasp::kOpen);
  CHECK_FALSE(m.grasp_for(42).has_value());
}

TEST_CASE("grasp names round trip and rest is open", "[grasp]") {
  for (int i = 0; i < kGraspCount; ++i) {
    const auto g = static_cast<Grasp>(i);
    CHECK(grasp_from_name(grasp_name(g)) == g);
  }
  CHECK(grasp_from_name("rest") == Grasp::kOpen);
  CHECK_FALSE(grasp_from_name("fist").has_value());
}

TEST_CASE("bad grasp maps name the entry and the allowed grasps", "[grasp]") {
  CHECK_THROWS_WITH(GraspMap::from_yaml("gestures:\n  - {label: 2, grasp: claw}\n", "g.yaml"),
                    Contains("g.yaml: gestures[0].grasp") && Contains("tripod"));
  CHECK_THROWS_WITH(
      GraspMap::from_yaml("gestures:\n  - {label: 2, grasp: open}\n  - {label: 2, grasp: power}\n"),
      Contains("twice"));
  CHECK_THROWS_WITH(GraspMap::from_yaml("foo: 1\n"), Contains("gestures"));
  CHECK_THROWS_AS(GraspMap::load("no/such.yaml"), digitus::FileError);
}
