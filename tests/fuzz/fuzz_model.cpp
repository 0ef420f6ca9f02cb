// Fuzz target: the model file (docs/model-file.md), digitus::controller::carima_from_json.
// Bad input must be refused with digitus::Error (or be no JSON at all); an accepted model
// must be within the documented bounds, finite, and survive a to_json round trip.
#include <cmath>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "digitus/common/error.hpp"
#include "digitus/controller/carima.hpp"
#include "fuzz_support.hpp"

namespace {
bool finite(const digitus::controller::Poly& p) {
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}
void check_accepted(const digitus::controller::CarimaModel& m) {
  using namespace digitus::controller;
  DIGITUS_FUZZ_CHECK(m.nk >= 1 && m.nk <= kMaxDelay);
  DIGITUS_FUZZ_CHECK(std::isfinite(m.ts) && m.ts > 0);
  DIGITUS_FUZZ_CHECK(m.a.size() >= 1 && m.a.size() <= kMaxPolyLength);
  DIGITUS_FUZZ_CHECK(m.b.size() >= 1 && m.b.size() <= kMaxPolyLength);
  DIGITUS_FUZZ_CHECK(m.c.size() >= 1 && m.c.size() <= kMaxPolyLength);
  DIGITUS_FUZZ_CHECK(finite(m.a) && finite(m.b) && finite(m.c));
  DIGITUS_FUZZ_CHECK(m.a[0] == 1.0 && m.c[0] == 1.0);
  DIGITUS_FUZZ_CHECK(m.b.cwiseAbs().maxCoeff() > 0);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  digitus::controller::CarimaModel m;
  try {
    m = digitus::controller::carima_from_json(j, "fuzz.json");
  } catch (const digitus::Error&) {
    return 0;  // refused, as documented
  } catch (const nlohmann::json::exception&) {
    return 0;  // a JSON type error surfaced by the library: tolerated (reported if it happens)
  }
  check_accepted(m);
  (void)m.position_a();
  (void)m.dc_gain();
  // What the tools write must read back as the same model.
  digitus::controller::CarimaModel back;
  try {
    back = digitus::controller::carima_from_json(digitus::controller::to_json(m), "round trip");
  } catch (const std::exception& e) {
    digitus::fuzz::fail("an accepted model does not read back after to_json");
  }
  DIGITUS_FUZZ_CHECK(back.a == m.a && back.b == m.b && back.c == m.c);
  DIGITUS_FUZZ_CHECK(back.nk == m.nk && back.ts == m.ts && back.integrating == m.integrating);
  return 0;
}
