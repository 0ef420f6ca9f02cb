#include <catch2/catch.hpp>

#include "digitus/common/error.hpp"
#include "digitus/intent/window.hpp"

using namespace digitus::intent;

TEST_CASE("sliding window emits at length, then every increment, oldest first", "[window]") {
  WindowConfig cfg;
  cfg.length = 6;
  cfg.increment = 4;
  cfg.channels = 2;
  SlidingWindow sw(cfg);
  std::vector<int> ready;
  for (int t = 0; t < 20; ++t) {
    const double s[2] = {static_cast<double>(t), -static_cast<double>(t)};
    if (sw.push(s, Eigen::VectorXd())) {
      ready.push_back(t);
      for (int r = 0; r < 6; ++r) {
        CHECK(sw.window()(r, 0) == t - 5 + r);
        CHECK(sw.window()(r, 1) == -(t - 5 + r));
      }
    }
  }
  CHECK(ready == std::vector<int>{5, 9, 13, 17});
}

TEST_CASE("sliding window applies the channel scale", "[window]") {
  WindowConfig cfg;
  cfg.length = 2;
  cfg.increment = 1;
  cfg.channels = 2;
  SlidingWindow sw(cfg);
  const Eigen::Vector2d scale(2.0, 0.5);
  const float a[2] = {1.0f, 4.0f};
  CHECK_FALSE(sw.push(a, scale));
  REQUIRE(sw.push(a, scale));
  CHECK(sw.window()(1, 0) == 2.0);
  CHECK(sw.window()(1, 1) == 2.0);
}

TEST_CASE("segments and window starts never straddle a label change", "[window]") {
  Eigen::VectorXi labels(12);
  labels << 0, 0, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2;
  const auto segs = label_segments(labels);
  REQUIRE(segs.size() == 3);
  CHECK(segs[1].begin == 2);
  CHECK(segs[1].end == 9);
  WindowConfig cfg;
  cfg.length = 3;
  cfg.increment = 2;
  CHECK(window_starts(segs[1], cfg) == std::vector<Eigen::Index>{2, 4, 6});
  CHECK(window_starts(segs[0], cfg).empty());
}

TEST_CASE("window config errors name the field", "[window]") {
  WindowConfig cfg;
  cfg.increment = 0;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Matchers::Contains("window.increment"));
}
