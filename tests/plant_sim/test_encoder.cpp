// The incremental encoder of the paper's figure 3: 250 counts = 360 deg on the output shaft.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "digitus/plant_sim/hand.hpp"

using namespace digitus::plant_sim;

TEST_CASE("the encoder quantizes to exactly 360/250 deg per count", "[plant][encoder]") {
  const double q = 360.0 / 250.0;
  REQUIRE(q == 1.44);
  Finger f(default_hand_params().fingers[1], Posture::kPalmUp);
  f.reset(0.0);
  std::set<std::int64_t> seen;
  std::int64_t prev = f.encoder_counts();
  // A slow sweep (about 15 deg/s at 10 %) sampled at 1 kHz sees every count once.
  for (int k = 0; k < 10000 && f.true_deg() < 100.0; ++k) {
    REQUIRE(f.step(10.0, 0.001) == StepStatus::kOk);
    const double m = f.measured_deg();
    const std::int64_t c = f.encoder_counts();
    CHECK(m == static_cast<double>(c) * 360.0 / 250.0);
    CHECK(std::fabs(m / q - std::round(m / q)) < 1e-9);
    CHECK(std::fabs(m - f.true_deg()) <= q / 2 + 1e-9);
    CHECK(c - prev >= 0);
    CHECK(c - prev <= 1);  // no count skipped
    prev = c;
    seen.insert(c);
  }
  REQUIRE(f.true_deg() >= 100.0);
  // Every count from 0 up to the last one was visited: the step between levels is one count.
  CHECK(static_cast<std::int64_t>(seen.size()) == *seen.rbegin() + 1);
  CHECK(*seen.begin() == 0);
  CHECK(*seen.rbegin() == std::llround(f.true_deg() / q));
}

TEST_CASE("a full turn is 250 counts", "[plant][encoder]") {
  auto p = default_hand_params().fingers[1];
  p.min_deg = 0.0;
  p.max_deg = 360.0;
  Finger f(p);
  f.reset(360.0);
  CHECK(f.encoder_counts() == 250);
  CHECK(f.measured_deg() == 360.0);
  f.reset(180.0);
  CHECK(f.encoder_counts() == 125);
}

TEST_CASE("encoder noise is seeded and bounded in counts", "[plant][encoder]") {
  auto p = default_hand_params().fingers[1];
  p.noise_deg = 0.3;
  Finger f(p, Posture::kPalmPerpendicular, 3);
  f.reset(50.0);  // 50 / 1.44 = 34.72 counts: near an edge, so noise flips it
  std::set<std::int64_t> seen;
  for (int k = 0; k < 2000; ++k) {
    (void)f.step(0.0, 0.01);
    seen.insert(f.encoder_counts());
  }
  CHECK(f.true_deg() == 50.0);
  CHECK(seen.size() >= 2);
  // 0.3 deg sigma cannot plausibly reach 5 sigma = 1.5 deg: at most the neighbouring counts.
  CHECK(*seen.begin() >= 33);
  CHECK(*seen.rbegin() <= 36);
}
