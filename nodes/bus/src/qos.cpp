#include "digitus/bus/qos.hpp"

#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::bus {
namespace {
// 0 means infinite: compare durations with that convention.
std::int64_t finite(std::int64_t ns) { return ns == kInfinite ? INT64_MAX : ns; }
}  // namespace

void Qos::validate(const std::string& where) const {
  auto fail = [&](const std::string& field, const std::string& allowed) {
    throw ConfigError(where + ": QoS field '" + field + "' is invalid; allowed: " + allowed);
  };
  if (history == History::kKeepLast && (depth < 1 || depth > 100000))
    fail("depth", "1..100000 for keep-last history");
  if (deadline_ns < 0) fail("deadline_ns", ">= 0 (0 = infinite)");
  if (lease_ns < 0) fail("lease_ns", ">= 0 (0 = infinite)");
  if (lifespan_ns < 0) fail("lifespan_ns", ">= 0 (0 = infinite)");
  if (max_blocking_ns < 0) fail("max_blocking_ns", ">= 0");
  if (ownership_strength < 0) fail("ownership_strength", ">= 0");
  if (lease_ns != kInfinite && lease_ns < 2 * kMs)
    fail("lease_ns", ">= 2 ms (liveliness is announced every lease/2)");
}

const char* incompatible_policy(const Qos& offered, const Qos& requested) {
  // DDS 1.4 section 2.2.3, "RxO" column: offered must be at least as strong as requested.
  if (offered.reliability < requested.reliability) return "RELIABILITY";
  if (offered.durability < requested.durability) return "DURABILITY";
  if (finite(offered.deadline_ns) > finite(requested.deadline_ns)) return "DEADLINE";
  if (offered.liveliness < requested.liveliness ||
      finite(offered.lease_ns) > finite(requested.lease_ns))
    return "LIVELINESS";
  if (offered.ownership != requested.ownership) return "OWNERSHIP";
  return "";
}

std::string to_string(const Qos& q) {
  std::ostringstream s;
  s << (q.reliability == Reliability::kReliable ? "reliable" : "best_effort") << ", "
    << (q.durability == Durability::kTransientLocal ? "transient_local" : "volatile") << ", "
    << (q.history == History::kKeepAll ? "keep_all" : "keep_last " + std::to_string(q.depth));
  if (q.deadline_ns != kInfinite) s << ", deadline " << q.deadline_ns / 1e6 << " ms";
  if (q.lease_ns != kInfinite) s << ", lease " << q.lease_ns / 1e6 << " ms";
  if (q.ownership == Ownership::kExclusive) s << ", exclusive " << q.ownership_strength;
  if (q.lifespan_ns != kInfinite) s << ", lifespan " << q.lifespan_ns / 1e6 << " ms";
  return s.str();
}

}  // namespace digitus::bus
