#pragma once
// The project's own plain message structs, one per topic type of idl/digitus.idl, generated
// from messages.def (the one list of fields besides the IDL). Nodes use only these; the
// vendor adapters convert them to and from the generated types. Every struct
// is trivially copyable and fixed-size (bounded sequences are an array plus a length), so the
// bus hands them between threads without allocating.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <cstring>
#include <string_view>
#include <type_traits>

#include "digitus/common/fingers.hpp"

namespace digitus::bus {

/// Finger ids, the key of the per-finger topics (ARCHITECTURE.md section 2).
enum class Finger : std::uint8_t {
  kThumb = 0,
  kIndex = 1,
  kMiddle = 2,
  kRing = 3,
  kLittle = 4,
  kThumbAbduction = 5
};
using digitus::kFingerCount;  // digitus/common/fingers.hpp
inline constexpr std::size_t kMaxWindow = 64;
inline constexpr std::size_t kMaxEmgChannels = 8;
inline constexpr std::size_t kMaxEmgSamples = 64;
inline constexpr std::size_t kMaxEmgValues = kMaxEmgChannels * kMaxEmgSamples;
/// Verdicts the gateway counts (GatewayStatus::verdicts): accepted, accepted_safe,
/// unknown_finger, not_finite, out_of_range, stale, future, out_of_sequence, wrong_owner,
/// no_state.
inline constexpr std::size_t kGatewayVerdicts = 10;
inline constexpr std::array<const char*, kGatewayVerdicts> kGatewayVerdictNames = {
    "accepted", "accepted_safe", "unknown_finger", "not_finite",      "out_of_range",
    "stale",    "future",        "out_of_sequence", "wrong_owner", "no_state"};

/// Name of a finger ("thumb", ..., "thumb_abduction"); "?" when out of range.
using digitus::finger_name;

/// A bounded sequence: capacity N fixed at compile time, length `size`. A length above N is
/// representable on purpose, so that writing it is a reported error, never a truncation.
template <class T, std::size_t N>
struct Bounded {
  static constexpr std::size_t kCapacity = N;
  std::array<T, N> data{};
  std::uint32_t size = 0;

  /// Appends a value; false (and unchanged) when full.
  [[nodiscard]] bool push_back(const T& v) {
    if (size >= N) return false;
    data[size++] = v;
    return true;
  }
  [[nodiscard]] bool valid() const { return size <= N; }
  const T* begin() const { return data.data(); }
  const T* end() const { return data.data() + (size <= N ? size : N); }
  T& operator[](std::size_t i) { return data[i]; }
  const T& operator[](std::size_t i) const { return data[i]; }
};

template <class V>
struct IsBounded : std::false_type {};
template <class T, std::size_t N>
struct IsBounded<Bounded<T, N>> : std::true_type {};

/// A bounded string of at most N characters (IDL string<N>), always NUL-terminated.
template <std::size_t N>
struct FixedString {
  static constexpr std::size_t kCapacity = N;
  std::array<char, N + 1> chars{};

  /// Sets the text; false (and unchanged) when longer than N.
  [[nodiscard]] bool assign(std::string_view s) {
    if (s.size() > N) return false;
    std::memcpy(chars.data(), s.data(), s.size());
    chars[s.size()] = '\0';
    return true;
  }
  std::string_view view() const { return std::string_view(chars.data()); }
  const char* c_str() const { return chars.data(); }
};

// ---- the messages, generated from messages.def (their one list besides the IDL) ----------
// DIGITUS_MESSAGE(T) ... DIGITUS_END_MESSAGE() becomes `struct T { ... };`, each field a
// member with its default (arrays zero-filled, sequences and strings empty).
#define DIGITUS_MESSAGE(Name) struct Name {
#define DIGITUS_FIELD(type, name, default_value) type name = default_value;
#define DIGITUS_ARRAY(type, name, n) std::array<type, n> name{};
#define DIGITUS_SEQUENCE(type, name, n) Bounded<type, n> name;
#define DIGITUS_STRING(name, n) FixedString<n> name;
#define DIGITUS_CONSTANTS(...) __VA_ARGS__
#define DIGITUS_END_MESSAGE() \
  }                           \
  ;
#include "digitus/bus/messages.def"

/// Fields<T>::visit(m, f) calls f(name, m.field) for each field of T, in IDL order.
template <class T>
struct Fields;
#define DIGITUS_MESSAGE(Name)           \
  template <>                           \
  struct Fields<Name> {                 \
    template <class M, class F>         \
    static void visit(M& m, F& f) {
#define DIGITUS_ANY_FIELD(name) f(#name, m.name);
#define DIGITUS_END_MESSAGE() \
  }                           \
  }                           \
  ;
#include "digitus/bus/messages.def"

/// Calls f(name, field) for each field of m, in IDL order (m may be const): the one generic
/// walk JSON, the bounds check and the test samples use.
template <class M, class F>
void visit_fields(M& m, F&& f) {
  Fields<std::remove_const_t<M>>::visit(m, f);
}

/// True when every bounded sequence of m holds at most its bound (fixed arrays and
/// FixedString are bounded by construction). Writers refuse a message that is not.
template <class M>
bool within_bounds(const M& m) {
  bool ok = true;
  visit_fields(m, [&ok](const char*, const auto& v) {
    if constexpr (IsBounded<std::decay_t<decltype(v)>>::value) ok = ok && v.valid();
  });
  return ok;
}

}  // namespace digitus::bus
