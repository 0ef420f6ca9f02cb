#pragma once
// The hand's six degrees of freedom, by id (the DDS key of the per-finger topics): five
// flexions and the thumb's abduction (ARCHITECTURE.md section 2). One table for every layer.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "digitus/common/error.hpp"

namespace digitus {

inline constexpr std::size_t kFingerCount = 6;

/// thumb 0, index 1, middle 2, ring 3, little 4, thumb_abduction 5.
inline constexpr std::array<std::string_view, kFingerCount> kFingerNames = {
    "thumb", "index", "middle", "ring", "little", "thumb_abduction"};

/// For error messages.
inline constexpr const char* kFingerNameList = "thumb, index, middle, ring, little, thumb_abduction";

/// The id of a finger name, or nullopt.
constexpr std::optional<std::size_t> find_finger(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kFingerCount; ++i) {
    if (kFingerNames[i] == name) return i;
  }
  return std::nullopt;
}

/// The id of a finger name; throws ConfigError listing the allowed names.
inline std::size_t finger_id(std::string_view name) {
  if (const auto id = find_finger(name)) return *id;
  throw ConfigError("finger '" + std::string(name) + "' is unknown; allowed: " + kFingerNameList);
}

/// The name of finger `id`; "?" when out of range.
constexpr std::string_view finger_name(std::size_t id) noexcept {
  return id < kFingerCount ? kFingerNames[id] : std::string_view("?");
}

}  // namespace digitus
