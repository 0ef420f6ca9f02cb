#pragma once
// The QoS of a topic endpoint, as a plain struct mapped faithfully to both vendors
// (fastdds_backend.cpp, cyclonedds_backend.cpp). Durations are in nanoseconds; 0 = infinite.
#include <cstdint>
#include <string>

namespace digitus::bus {

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Durability : std::uint8_t { kVolatile, kTransientLocal };
enum class History : std::uint8_t { kKeepLast, kKeepAll };
enum class Liveliness : std::uint8_t { kAutomatic, kManualByParticipant, kManualByTopic };
enum class Ownership : std::uint8_t { kShared, kExclusive };

inline constexpr std::int64_t kInfinite = 0;
inline constexpr std::int64_t kMs = 1'000'000;

/// QoS of one writer or reader. Policies a reader "requests" and a writer "offers" follow the
/// DDS request-offered rules (reliability, durability, deadline, liveliness, ownership kind).
struct Qos {
  Reliability reliability = Reliability::kBestEffort;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  std::int32_t depth = 1;                ///< keep-last depth (>= 1)
  std::int64_t deadline_ns = kInfinite;  ///< per instance
  Liveliness liveliness = Liveliness::kAutomatic;
  std::int64_t lease_ns = kInfinite;  ///< liveliness lease duration
  Ownership ownership = Ownership::kShared;
  std::int32_t ownership_strength = 0;  ///< writer side, exclusive ownership
  std::int64_t lifespan_ns = kInfinite;
  std::int64_t max_blocking_ns = 100 * kMs;  ///< reliable writer blocking bound

  /// Throws ConfigError naming the field when a value is out of range.
  void validate(const std::string& where) const;
};

/// Name of a policy violated by a writer/reader pair ("RELIABILITY", ...), "" when compatible.
/// Mirrors the DDS request-offered rules; the fake backend uses it, tests check it.
const char* incompatible_policy(const Qos& offered, const Qos& requested);

std::string to_string(const Qos& q);

}  // namespace digitus::bus
