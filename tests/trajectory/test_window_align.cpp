// Window alignment on the consumer side, against windows that encode their own tick.
#include <catch2/catch.hpp>

#include <array>

#include "digitus/trajectory/window_align.hpp"

using namespace digitus::trajectory;

namespace {
// A window for tick k0 whose value j is the tick it stands for: w[j] = k0 + j.
std::array<double, 21> tick_window(std::int64_t k0) {
  std::array<double, 21> w{};
  for (std::size_t j = 0; j < w.size(); ++j)
    w[j] = static_cast<double>(k0) + static_cast<double>(j);
  return w;
}
}  // namespace

TEST_CASE("a fresh window is copied as is", "[align]") {
  const auto w = tick_window(100);
  std::array<double, 21> out{};
  const AlignStatus st = align_window(w.data(), 21, 100, 100, out.data(), 21, 3);
  CHECK(st.ok());
  CHECK(st.bits == 0);
  CHECK(out == w);
}

TEST_CASE("an older window is shifted by its age and the last value held", "[align]") {
  const auto w = tick_window(100);
  std::array<double, 21> out{};
  const AlignStatus st = align_window(w.data(), 21, 100, 103, out.data(), 21, 5);
  CHECK(st.age == 3);
  CHECK(st.ok());
  CHECK(st.has(AlignFlag::kHeldPastEnd));
  // out[i] stands for tick 103 + i while the window covers it (up to tick 120), then holds.
  for (int i = 0; i < 21; ++i) {
    const double expect = 103 + i <= 120 ? 103.0 + i : 120.0;
    CHECK(out[static_cast<std::size_t>(i)] == expect);
  }
}

TEST_CASE("a window older than max_age is stale - a shorter request is not held", "[align]") {
  const auto w = tick_window(0);
  std::array<double, 10> out{};
  AlignStatus st = align_window(w.data(), 21, 0, 4, out.data(), 10, 3);
  CHECK(st.has(AlignFlag::kStale));
  CHECK_FALSE(st.has(AlignFlag::kHeldPastEnd));  // ticks 4..13 are inside the window
  CHECK_FALSE(st.ok());
  CHECK(out[0] == 4.0);
  CHECK(out[9] == 13.0);
  // Far past the end: every value is the last one.
  st = align_window(w.data(), 21, 0, 50, out.data(), 10, 100);
  CHECK(st.has(AlignFlag::kHeldPastEnd));
  CHECK_FALSE(st.has(AlignFlag::kStale));
  for (double x : out) CHECK(x == 20.0);
}

TEST_CASE("a window from the future fills the gap with its first value", "[align]") {
  const auto w = tick_window(10);
  std::array<double, 5> out{};
  const AlignStatus st = align_window(w.data(), 21, 10, 8, out.data(), 5, 3);
  CHECK(st.has(AlignFlag::kAhead));
  CHECK(st.age == -2);
  CHECK(out == std::array<double, 5>{10, 10, 10, 11, 12});
}

TEST_CASE("bad arguments write nothing", "[align]") {
  const auto w = tick_window(0);
  std::array<double, 3> out{-1, -1, -1};
  CHECK(align_window(nullptr, 21, 0, 0, out.data(), 3, 3).has(AlignFlag::kInvalidArgument));
  CHECK(align_window(w.data(), 0, 0, 0, out.data(), 3, 3).has(AlignFlag::kInvalidArgument));
  CHECK(align_window(w.data(), 21, 0, 0, nullptr, 3, 3).has(AlignFlag::kInvalidArgument));
  CHECK(align_window(w.data(), 21, 0, 0, out.data(), 0, 3).has(AlignFlag::kInvalidArgument));
  CHECK(out[0] == -1);
}
