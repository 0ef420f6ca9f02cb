#pragma once
// Deterministic test samples: every field of every type is a function of (key, seq), so a
// reader in another process (or vendor) can rebuild what the writer must have sent and
// compare field by field. Bounded sequences and strings are filled to their bound.
#include <cstdint>
#include <string>
#include <type_traits>

#include "digitus/bus/messages.hpp"
#include "digitus/bus/topics.hpp"

namespace digitus::bus::testing {

/// Keys written per topic: 6 fingers on per-finger topics, 3 node names on system/status.
inline int key_count(TypeId t) {
  if (t == TypeId::kNodeStatus) return 3;
  return topic_info(t).keyed ? static_cast<int>(kFingerCount) : 1;
}

// One generic filler over visit_fields: a new message or field needs nothing here.
//   finger = key (per-finger topics), node = "node_<key>" (system/status), seq and tick = seq,
//   stamp_ns = 0 (the writer stamps it); any other number a function of (seq, key, field
//   index, element index), exact in its type and signed where the type is; bool alternates;
//   strings and bounded sequences filled to their bound.
struct Filler {
  int key;
  std::uint64_t seq;
  std::uint64_t field = 0;

  template <class V>
  void operator()(const char* name, V& v) {
    ++field;
    const std::string n(name);
    if constexpr (std::is_arithmetic_v<V>) {
      if (n == "finger") {
        v = static_cast<V>(key);
        return;
      }
      if (n == "seq" || n == "tick") {
        v = static_cast<V>(seq);
        return;
      }
      if (n == "stamp_ns") return;
    }
    if constexpr (std::is_same_v<V, FixedString<31>>) {
      if (n == "node") {
        (void)v.assign("node_" + std::to_string(key));
        return;
      }
    }
    value(v, 0);
  }
  std::uint64_t base(std::size_t element) const {
    return (seq * 7 + field * 31 + static_cast<std::uint64_t>(key) * 5 + element * 3) % 200;
  }
  template <class V>
  void value(V& v, std::size_t element) const {
    if constexpr (std::is_same_v<V, bool>) {
      v = (base(element) % 2) == 1;
    } else if constexpr (std::is_floating_point_v<V>) {
      v = static_cast<V>(static_cast<double>(base(element)) - 99.75);  // exact in a float
    } else if constexpr (std::is_signed_v<V>) {
      v = static_cast<V>(static_cast<std::int64_t>(base(element)) - 100);
    } else {
      v = static_cast<V>(base(element));  // < 200: fits an octet
    }
  }
  template <std::size_t N>
  void value(FixedString<N>& s, std::size_t) const {
    std::string text(N, 'a');
    for (std::size_t c = 0; c < N; ++c) text[c] = static_cast<char>('a' + base(c) % 26);
    (void)s.assign(text);
  }
  template <class T, std::size_t N>
  void value(Bounded<T, N>& b, std::size_t) const {
    b.size = static_cast<std::uint32_t>(N);
    for (std::size_t i = 0; i < N; ++i) value(b.data[i], i);
  }
  template <class T, std::size_t N>
  void value(std::array<T, N>& a, std::size_t) const {
    for (std::size_t i = 0; i < N; ++i) value(a[i], i);
  }
};

/// The key index of a received sample (finger, or K of "node_K"), -1 when unexpected.
template <class T>
int key_of(const T& m) {
  if constexpr (std::is_same_v<T, NodeStatus>) {
    const auto v = m.node.view();
    if (v.size() != 6 || v.substr(0, 5) != "node_") return -1;
    return v[5] - '0';
  } else if constexpr (std::is_same_v<T, TrajectoryWindow> || std::is_same_v<T, MotorCommand> ||
                       std::is_same_v<T, FingerState>) {
    return m.finger;
  } else {
    return 0;
  }
}

template <class T>
T make_sample(int key, std::uint64_t seq) {
  T m{};
  visit_fields(m, Filler{key, seq});
  return m;
}

}  // namespace digitus::bus::testing
