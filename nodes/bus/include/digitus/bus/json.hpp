#pragma once
// JSON <-> message struct conversion for every topic type, written once (a type registry);
// digitus-topic and the test probe use it. Not for the per-cycle path (it allocates).
#include <string>

#include <nlohmann/json.hpp>

#include "digitus/bus/topics.hpp"

namespace digitus::bus {

/// The message at `msg` (the struct of type t) as a JSON object, one key per field.
nlohmann::json to_json(TypeId t, const void* msg);

/// Fills the struct of type t at `msg` from a JSON object. Missing fields keep their values;
/// unknown fields, wrong types, out-of-range numbers and over-long sequences/strings throw
/// DataError naming the field and what is allowed (never a silent truncation).
void from_json(TypeId t, const nlohmann::json& j, void* msg);

/// The fields of type t with their JSON types and bounds, for --help texts.
std::string describe_fields(TypeId t);

template <class T>
nlohmann::json to_json(const T& msg) {
  return to_json(TypeOf<T>::kId, &msg);
}
template <class T>
T from_json(const nlohmann::json& j) {
  T msg{};
  from_json(TypeOf<T>::kId, j, &msg);
  return msg;
}

}  // namespace digitus::bus
