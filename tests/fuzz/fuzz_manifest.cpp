// Fuzz target: the launcher's manifest parser (digitus::launch::parse_manifest,
// docs/launch.md). Bad input must be refused with digitus::Error (FileError for YAML syntax,
// ConfigError naming file:line and field); an accepted manifest must be consistent: unique
// names, dependencies started first, non-negative durations.
#include <cmath>
#include <cstdint>
#include <set>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/launch/manifest.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const digitus::launch::Variables vars = {{"MANIFEST_DIR", "/m"},
                                                  {"SOURCE_DIR", "/src"},
                                                  {"BUILD_DIR", "/build"},
                                                  {"OUT_DIR", "/out"}};
  digitus::launch::Manifest m;
  try {
    m = digitus::launch::parse_manifest(text, "fuzz.yaml", vars);
  } catch (const digitus::Error&) {
    return 0;
  }
  DIGITUS_FUZZ_CHECK(std::isfinite(m.duration_s) && m.duration_s >= 0);
  DIGITUS_FUZZ_CHECK(std::isfinite(m.grace_s) && m.grace_s >= 0);
  DIGITUS_FUZZ_CHECK(std::isfinite(m.ts) && m.ts > 0);
  std::set<std::string> started;
  for (const auto& n : m.nodes) {
    DIGITUS_FUZZ_CHECK(!n.name.empty());
    DIGITUS_FUZZ_CHECK(started.insert(n.name).second);  // unique
    for (const auto& d : n.depends_on) DIGITUS_FUZZ_CHECK(started.count(d) == 1);  // order
    DIGITUS_FUZZ_CHECK(n.board.empty() || m.boards.count(n.board) == 1);
    DIGITUS_FUZZ_CHECK(n.max_restarts >= 0);
    DIGITUS_FUZZ_CHECK(std::isfinite(n.backoff_s) && n.backoff_s >= 0);
    DIGITUS_FUZZ_CHECK(std::isfinite(n.backoff_max_s) && n.backoff_max_s >= 0);
    DIGITUS_FUZZ_CHECK(std::isfinite(n.ready_timeout_s) && n.ready_timeout_s >= 0);
  }
  return 0;
}
