#include <catch2/catch.hpp>

#include "digitus/common/error.hpp"
#include "digitus/intent/postprocess.hpp"

using namespace digitus::intent;

TEST_CASE("majority vote over the last n decisions", "[postprocess]") {
  MajorityVote v(3, 4);
  CHECK(v.push(1) == 1);
  CHECK(v.push(2) == 2);  // tie 1:1 -> most recent
  CHECK(v.push(2) == 2);
  CHECK(v.push(1) == 2);  // window {2, 2, 1}
  CHECK(v.push(1) == 1);  // window {2, 1, 1}
  CHECK(v.push(3) == 1);  // window {1, 1, 3}
  CHECK(v.push(3) == 3);  // window {1, 3, 3}
  v.reset();
  CHECK(v.push(0) == 0);
  CHECK_THROWS_AS(MajorityVote(0, 3), digitus::ConfigError);
}

TEST_CASE("onset detector with hysteresis and hold", "[postprocess]") {
  OnsetDetector d(1.0, 0.5, 2);
  CHECK_FALSE(d.update(2.0));  // one window above: not yet
  CHECK(d.update(2.0));        // two: onset
  CHECK(d.update(0.7));        // between off and on: stays active
  CHECK(d.update(0.1));        // one below off
  CHECK_FALSE(d.update(0.1));  // two: rest
  CHECK_FALSE(d.update(0.9));
  CHECK_THROWS_AS(OnsetDetector(0.5, 1.0), digitus::ConfigError);
}

TEST_CASE("confidence rejection", "[postprocess]") {
  ConfidenceRejector r{0.8};
  CHECK(r.accept(0.8));
  CHECK_FALSE(r.accept(0.79));
}
