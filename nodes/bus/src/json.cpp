#include "digitus/bus/json.hpp"

#include <limits>
#include <set>
#include <sstream>
#include <type_traits>

#include "digitus/bus/messages.hpp"
#include "digitus/common/error.hpp"

namespace digitus::bus {
namespace {
using nlohmann::json;

// One visitor per direction over each struct's one field list (visit_fields, messages.hpp).
struct ToJson {
  json& j;
  template <class V>
  void operator()(const char* name, const V& v) {
    j[name] = value(v);
  }
  template <class V>
  static json value(const V& v) {
    if constexpr (std::is_same_v<V, bool> || std::is_arithmetic_v<V>) {
      return v;
    } else {
      return value_of(v);
    }
  }
  template <std::size_t N>
  static json value_of(const FixedString<N>& s) {
    return std::string(s.view());
  }
  template <class T, std::size_t N>
  static json value_of(const Bounded<T, N>& b) {
    return json(std::vector<T>(b.begin(), b.end()));
  }
  template <class T, std::size_t N>
  static json value_of(const std::array<T, N>& a) {
    return json(std::vector<T>(a.begin(), a.end()));
  }
};

struct FromJson {
  const json& j;
  std::string type;
  std::set<std::string> seen;

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw DataError(type + "." + field + ": " + what);
  }
  template <class V>
  void operator()(const char* name, V& v) {
    seen.insert(name);
    auto it = j.find(name);
    if (it == j.end()) return;
    read(name, *it, v);
  }
  template <class V>
  void read(const std::string& f, const json& x, V& v) const {
    if constexpr (std::is_same_v<V, bool>) {
      if (!x.is_boolean()) fail(f, "expected true or false");
      v = x.get<bool>();
    } else if constexpr (std::is_floating_point_v<V>) {
      if (!x.is_number()) fail(f, "expected a number");
      v = x.get<V>();
    } else if constexpr (std::is_integral_v<V>) {
      if (!x.is_number_integer()) fail(f, "expected an integer");
      const bool neg = x.is_number_unsigned() ? false : x.get<std::int64_t>() < 0;
      if (neg && std::is_unsigned_v<V>) fail(f, "expected a non-negative integer");
      if (neg) {
        const auto n = x.get<std::int64_t>();
        if (n < static_cast<std::int64_t>(std::numeric_limits<V>::min()))
          fail(f, "below the minimum " + std::to_string(std::numeric_limits<V>::min()));
        v = static_cast<V>(n);
      } else {
        const auto n = x.get<std::uint64_t>();
        if (n > static_cast<std::uint64_t>(std::numeric_limits<V>::max()))
          fail(f, "above the maximum " + std::to_string(std::numeric_limits<V>::max()));
        v = static_cast<V>(n);
      }
    } else {
      read_compound(f, x, v);
    }
  }
  template <std::size_t N>
  void read_compound(const std::string& f, const json& x, FixedString<N>& s) const {
    if (!x.is_string()) fail(f, "expected a string");
    const auto str = x.get<std::string>();
    if (!s.assign(str))
      fail(f, "string of " + std::to_string(str.size()) + " characters exceeds its bound " +
                  std::to_string(N));
  }
  template <class T, std::size_t N>
  void read_compound(const std::string& f, const json& x, Bounded<T, N>& b) const {
    if (!x.is_array()) fail(f, "expected an array of at most " + std::to_string(N));
    if (x.size() > N)
      fail(f, "sequence of " + std::to_string(x.size()) + " elements exceeds its bound " +
                  std::to_string(N));
    b.size = static_cast<std::uint32_t>(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      read(f + "[" + std::to_string(i) + "]", x[i], b.data[i]);
  }
  template <class T, std::size_t N>
  void read_compound(const std::string& f, const json& x, std::array<T, N>& a) const {
    if (!x.is_array() || x.size() != N)
      fail(f, "expected an array of exactly " + std::to_string(N) + " elements");
    for (std::size_t i = 0; i < N; ++i) read(f + "[" + std::to_string(i) + "]", x[i], a[i]);
  }
};

struct Describe {
  std::ostringstream& out;
  template <class V>
  void operator()(const char* name, const V&) {
    out << "  " << name << ": " << kind(static_cast<const V*>(nullptr)) << "\n";
  }
  template <class V>
  static std::string kind(const V*) {
    if constexpr (std::is_same_v<V, bool>)
      return "bool";
    else if constexpr (std::is_floating_point_v<V>)
      return "number";
    else if constexpr (std::is_integral_v<V>)
      return "integer";
    else
      return "?";
  }
  template <std::size_t N>
  static std::string kind(const FixedString<N>*) {
    return "string (<= " + std::to_string(N) + ")";
  }
  template <class T, std::size_t N>
  static std::string kind(const Bounded<T, N>*) {
    return "array (<= " + std::to_string(N) + ") of " + kind(static_cast<const T*>(nullptr));
  }
  template <class T, std::size_t N>
  static std::string kind(const std::array<T, N>*) {
    return "array (== " + std::to_string(N) + ") of " + kind(static_cast<const T*>(nullptr));
  }
};

}  // namespace

json to_json(TypeId t, const void* msg) {
  return visit_type(t, [&](auto tag) {
    using T = decltype(tag);
    json j = json::object();
    ToJson v{j};
    visit_fields(*static_cast<const T*>(msg), v);
    return j;
  });
}

void from_json(TypeId t, const json& j, void* msg) {
  const std::string type(topic_info(t).type_name);
  if (!j.is_object()) throw DataError(type + ": expected a JSON object, got " + j.dump());
  visit_type(t, [&](auto tag) {
    using T = decltype(tag);
    FromJson v{j, type, {}};
    visit_fields(*static_cast<T*>(msg), v);
    for (auto it = j.begin(); it != j.end(); ++it)
      if (v.seen.count(it.key()) == 0)
        throw DataError(type + ": unknown field '" + it.key() + "'; fields:\n" +
                        describe_fields(t));
    return 0;
  });
}

std::string describe_fields(TypeId t) {
  std::ostringstream out;
  visit_type(t, [&](auto tag) {
    Describe d{out};
    visit_fields(tag, d);
    return 0;
  });
  return out.str();
}

}  // namespace digitus::bus
