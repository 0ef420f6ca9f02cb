// Fuzz target: the bus JSON codec (digitus::bus::from_json, every topic type), what
// digitus-topic pub reads. The input is parsed as JSON once and given to every type. Bad
// input must be refused with digitus::Error (DataError naming the field); an accepted message
// must be valid (bounded sequences within capacity, strings terminated) and round-trip
// through to_json unchanged.
#include <cstdint>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

#include "digitus/bus/json.hpp"
#include "digitus/bus/topics.hpp"
#include "digitus/common/error.hpp"
#include "fuzz_support.hpp"

namespace {
using namespace digitus;

template <class T, std::size_t N>
void check_field(const bus::Bounded<T, N>& v) {
  DIGITUS_FUZZ_CHECK(v.valid());
}
template <std::size_t N>
void check_field(const bus::FixedString<N>& s) {
  DIGITUS_FUZZ_CHECK(std::memchr(s.chars.data(), '\0', N + 1) != nullptr);
}
template <class T>
void check_field(const T&) {}

template <class T>
void one_type(bus::TypeId t, const nlohmann::json& j) {
  T m{};
  try {
    bus::from_json(t, j, &m);
  } catch (const digitus::Error&) {
    return;
  } catch (const nlohmann::json::exception&) {
    return;
  }
  bus::visit_fields(m, [](const char*, const auto& field) { check_field(field); });
  // What digitus-topic echo prints must be what pub reads back.
  const nlohmann::json out = bus::to_json(t, &m);
  T back{};
  try {
    bus::from_json(t, out, &back);
  } catch (const std::exception&) {
    digitus::fuzz::fail("an accepted message does not read back from its own to_json");
  }
  DIGITUS_FUZZ_CHECK(bus::to_json(t, &back).dump() == out.dump());
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  for (std::size_t i = 0; i < bus::kTypeCount; ++i) {
    const auto t = static_cast<bus::TypeId>(i);
    bus::visit_type(t, [&](auto proto) { one_type<decltype(proto)>(t, j); });
  }
  return 0;
}
