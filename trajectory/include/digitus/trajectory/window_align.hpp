#pragma once
// Consumer side of a TrajectoryWindow (docs/architecture.md, "Control timing"): a window
// computed for tick k0 is used by a controller at its own tick k. Shift by the age k - k0 and
// hold the last value past the window's end; flag it. Never throws nor allocates.
#include <cstdint>

namespace digitus::trajectory {

/// Bits of AlignStatus::bits.
enum class AlignFlag : std::uint32_t {
  kHeldPastEnd = 1u << 0,      ///< some output samples repeat the window's last value
  kStale = 1u << 1,            ///< k - k0 > max_age: the producer is late (values still written)
  kAhead = 1u << 2,            ///< k < k0: window from the future; its first value fills the gap
  kInvalidArgument = 1u << 3,  ///< null pointer, empty window, out_len < 1: nothing written
};

/// Result of align_window(): flags and the window's age in ticks.
struct [[nodiscard]] AlignStatus {
  std::uint32_t bits = 0;
  std::int64_t age = 0;  ///< k - k0, ticks
  [[nodiscard]] constexpr bool has(AlignFlag f) const noexcept {
    return (bits & static_cast<std::uint32_t>(f)) != 0;
  }
  constexpr void set(AlignFlag f) noexcept { bits |= static_cast<std::uint32_t>(f); }
  /// Usable as is: valid, not stale. Held values are normal near the end of a window.
  [[nodiscard]] constexpr bool ok() const noexcept {
    return !has(AlignFlag::kInvalidArgument) && !has(AlignFlag::kStale);
  }
};

/// A window computed for tick k0 is stale at tick k when it is more than max_age ticks old.
[[nodiscard]] constexpr bool window_stale(std::int64_t k0, std::int64_t k,
                                          std::int64_t max_age) noexcept {
  return k - k0 > max_age;
}

/// out[i] = window[clamp(i + k - k0, 0, window_len - 1)], i = 0..out_len-1.
AlignStatus align_window(const double* window, int window_len, std::int64_t k0, std::int64_t k,
                         double* out, int out_len, std::int64_t max_age) noexcept;

}  // namespace digitus::trajectory
