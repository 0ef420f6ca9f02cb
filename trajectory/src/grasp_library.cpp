#include "digitus/trajectory/grasp_library.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"

namespace digitus::trajectory {

// The text of trajectory/config/grasps.yaml, compiled in (build tree, default_grasps.cpp).
const char* default_grasps_yaml() noexcept;

namespace {

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string at(const std::string& where, const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? where + ":" + std::to_string(m.line + 1) : where;
}

[[noreturn]] void fail(const std::string& where, const YAML::Node& n, const std::string& msg) {
  throw ConfigError(at(where, n) + ": " + msg);
}

double read_number(const YAML::Node& n, const std::string& where, const std::string& key) {
  if (!n.IsScalar()) {
    fail(where, n, key + " must be a number");
  }
  const std::string& s = n.Scalar();
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || !std::isfinite(x)) {
    fail(where, n, key + " must be a finite number, got '" + s + "'");
  }
  return x;
}

std::string read_string(const YAML::Node& n, const std::string& where, const std::string& key) {
  if (!n.IsScalar()) {
    fail(where, n, key + " must be a string");
  }
  return n.Scalar();
}

void require_map(const YAML::Node& n, const std::string& where, const std::string& key) {
  if (!n.IsMap()) {
    fail(where, n, key + " must be a mapping");
  }
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 32) {
    return false;
  }
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::size_t read_finger_key(const YAML::Node& key, const std::string& where,
                            const std::string& parent) {
  const std::string name = read_string(key, where, parent + " key");
  const auto f = finger_index(name);
  if (!f) {
    fail(where, key,
         "unknown finger '" + name + "' in " + parent + "; allowed: " + finger_name_list());
  }
  return *f;
}

LimitArray read_limits(const YAML::Node& node, const std::string& where) {
  LimitArray limits = kDefaultLimits;
  require_map(node, where, "joint_limits");
  for (const auto& kv : node) {
    const std::size_t f = read_finger_key(kv.first, where, "joint_limits");
    const std::string key = "joint_limits." + std::string(kFingerNames[f]);
    require_map(kv.second, where, key);
    for (const auto& lk : kv.second) {
      const std::string k = read_string(lk.first, where, key + " key");
      if (k == "min_deg") {
        limits[f].min_deg = read_number(lk.second, where, key + ".min_deg");
      } else if (k == "max_deg") {
        limits[f].max_deg = read_number(lk.second, where, key + ".max_deg");
      } else {
        fail(where, lk.first, "unknown key '" + k + "' in " + key + "; allowed: min_deg, max_deg");
      }
    }
    if (!(limits[f].max_deg > limits[f].min_deg)) {
      fail(where, kv.second,
           key + ": max_deg = " + fmt(limits[f].max_deg) +
               " must be > min_deg = " + fmt(limits[f].min_deg));
    }
  }
  return limits;
}

GraspSpec read_grasp(const std::string& name, const YAML::Node& node, const LimitArray& limits,
                     const std::string& where) {
  const std::string g = "grasps." + name;
  require_map(node, where, g);
  GraspSpec spec;
  spec.name = name;
  bool have_duration = false, have_target = false, have_profile = false;
  for (const auto& kv : node) {
    const std::string k = read_string(kv.first, where, g + " key");
    if (k == "profile") {
      const std::string p = read_string(kv.second, where, g + ".profile");
      const auto prof = parse_profile(p);
      if (!prof) {
        fail(where, kv.second,
             g + ".profile = '" + p + "' is unknown; allowed: linear, minimum_jerk");
      }
      spec.profile = *prof;
      have_profile = true;
    } else if (k == "duration_s") {
      spec.duration_s = read_number(kv.second, where, g + ".duration_s");
      if (!(spec.duration_s >= GraspLibrary::kMinDuration &&
            spec.duration_s <= GraspLibrary::kMaxDuration)) {
        fail(where, kv.second,
             g + ".duration_s = " + fmt(spec.duration_s) + " is out of range; allowed [" +
                 fmt(GraspLibrary::kMinDuration) + ", " + fmt(GraspLibrary::kMaxDuration) + "] s");
      }
      have_duration = true;
    } else if (k == "target_deg") {
      require_map(kv.second, where, g + ".target_deg");
      std::array<bool, kFingerCount> seen{};
      for (const auto& tk : kv.second) {
        const std::size_t f = read_finger_key(tk.first, where, g + ".target_deg");
        const std::string key = g + ".target_deg." + std::string(kFingerNames[f]);
        if (seen[f]) {
          fail(where, tk.first, key + " is given twice");
        }
        seen[f] = true;
        const double x = read_number(tk.second, where, key);
        if (!limits[f].contains(x)) {
          fail(where, tk.second,
               key + " = " + fmt(x) + " is outside the joint limits; allowed [" +
                   fmt(limits[f].min_deg) + ", " + fmt(limits[f].max_deg) + "] deg");
        }
        spec.target_deg[f] = x;
      }
      for (std::size_t f = 0; f < kFingerCount; ++f) {
        if (!seen[f]) {
          fail(where, kv.second,
               g + ".target_deg." + std::string(kFingerNames[f]) +
                   " is missing; every finger needs a target (" + finger_name_list() + ")");
        }
      }
      have_target = true;
    } else if (k == "delay_s") {
      require_map(kv.second, where, g + ".delay_s");
      for (const auto& dk : kv.second) {
        const std::size_t f = read_finger_key(dk.first, where, g + ".delay_s");
        const std::string key = g + ".delay_s." + std::string(kFingerNames[f]);
        const double d = read_number(dk.second, where, key);
        if (!(d >= 0.0 && d <= GraspLibrary::kMaxDelay)) {
          fail(where, dk.second,
               key + " = " + fmt(d) + " is out of range; allowed [0, " +
                   fmt(GraspLibrary::kMaxDelay) + "] s");
        }
        spec.delay_s[f] = d;
      }
    } else {
      fail(where, kv.first,
           "unknown key '" + k + "' in " + g +
               "; allowed: profile, duration_s, target_deg, delay_s");
    }
  }
  if (!have_profile) {
    fail(where, node, g + ".profile is missing (linear | minimum_jerk)");
  }
  if (!have_duration) {
    fail(where, node, g + ".duration_s is missing");
  }
  if (!have_target) {
    fail(where, node, g + ".target_deg is missing");
  }
  return spec;
}

}  // namespace

std::string_view canonical_grasp_name(int id) noexcept {
  if (id < 0 || static_cast<std::size_t>(id) >= kCanonicalGrasps.size()) {
    return {};
  }
  return kCanonicalGrasps[static_cast<std::size_t>(id)];
}

double GraspSpec::total_time() const noexcept {
  return duration_s + *std::max_element(delay_s.begin(), delay_s.end());
}

GraspLibrary GraspLibrary::defaults() {
  return from_yaml(default_grasps_yaml(), "<embedded grasps.yaml>");
}

GraspLibrary GraspLibrary::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw FileError("cannot open grasp library '" + path + "'");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return from_yaml(ss.str(), path);
}

GraspLibrary GraspLibrary::from_yaml(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const std::string line = e.mark.line >= 0 ? ":" + std::to_string(e.mark.line + 1) : "";
    throw ConfigError(where + line + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) {
    throw ConfigError(where +
                      ": the grasp library must be a mapping with 'grasps' "
                      "(and optionally 'joint_limits', 'aliases')");
  }
  GraspLibrary lib;
  // joint_limits first: targets are checked against them whatever the key order.
  for (const auto& kv : root) {
    if (kv.first.IsScalar() && kv.first.Scalar() == "joint_limits") {
      lib.limits_ = read_limits(kv.second, where);
    }
  }
  YAML::Node grasps_node, aliases_node;
  bool have_grasps = false, have_aliases = false;  // a default YAML::Node tests true
  for (const auto& kv : root) {
    const std::string k = read_string(kv.first, where, "top-level key");
    if (k == "grasps") {
      grasps_node = kv.second;
      have_grasps = true;
    } else if (k == "aliases") {
      aliases_node = kv.second;
      have_aliases = !kv.second.IsNull();
    } else if (k != "joint_limits") {
      fail(where, kv.first,
           "unknown top-level key '" + k + "'; allowed: joint_limits, grasps, aliases");
    }
  }
  if (!have_grasps) {
    throw ConfigError(where + ": 'grasps' is missing");
  }
  require_map(grasps_node, where, "grasps");

  std::vector<GraspSpec> read;
  for (const auto& kv : grasps_node) {
    const std::string name = read_string(kv.first, where, "grasp name");
    if (!valid_name(name)) {
      fail(where, kv.first, "grasp name '" + name + "' is invalid; allowed: 1-32 of [a-z0-9_]");
    }
    for (const auto& g : read) {
      if (g.name == name) {
        fail(where, kv.first, "grasp '" + name + "' is defined twice");
      }
    }
    read.push_back(read_grasp(name, kv.second, lib.limits_, where));
  }
  // Canonical grasps first, at their intent ids; then the others in file order.
  std::string missing;
  for (const auto c : kCanonicalGrasps) {
    auto it =
        std::find_if(read.begin(), read.end(), [&](const GraspSpec& g) { return g.name == c; });
    if (it == read.end()) {
      missing += (missing.empty() ? "" : ", ") + std::string(c);
    } else {
      lib.grasps_.push_back(*it);
    }
  }
  if (!missing.empty()) {
    fail(where, grasps_node, "grasps is missing the grasp(s) the intent side uses: " + missing);
  }
  for (const auto& g : read) {
    if (std::find(kCanonicalGrasps.begin(), kCanonicalGrasps.end(), g.name) ==
        kCanonicalGrasps.end()) {
      lib.grasps_.push_back(g);
    }
  }

  if (have_aliases) {
    require_map(aliases_node, where, "aliases");
    for (const auto& kv : aliases_node) {
      const std::string alias = read_string(kv.first, where, "alias name");
      const std::string target = read_string(kv.second, where, "aliases." + alias);
      if (!valid_name(alias)) {
        fail(where, kv.first, "alias '" + alias + "' is invalid; allowed: 1-32 of [a-z0-9_]");
      }
      if (lib.find(alias)) {
        fail(where, kv.first, "alias '" + alias + "' clashes with a grasp or alias of that name");
      }
      const auto idx = lib.find(target);
      if (!idx) {
        fail(where, kv.second,
             "aliases." + alias + " = '" + target + "' is not a grasp; known: " + lib.name_list());
      }
      lib.aliases_.emplace_back(alias, *idx);
    }
  }
  return lib;
}

std::optional<std::size_t> GraspLibrary::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < grasps_.size(); ++i) {
    if (grasps_[i].name == name) {
      return i;
    }
  }
  for (const auto& a : aliases_) {
    if (a.first == name) {
      return a.second;
    }
  }
  return std::nullopt;
}

std::size_t GraspLibrary::index_of(std::string_view name) const {
  const auto i = find(name);
  if (!i) {
    throw ConfigError("unknown grasp '" + std::string(name) + "'; known: " + name_list());
  }
  return *i;
}

std::string GraspLibrary::name_list() const {
  std::string s;
  for (const auto& g : grasps_) {
    s += (s.empty() ? "" : ", ") + g.name;
  }
  for (const auto& a : aliases_) {
    s += ", " + a.first + " (= " + grasps_[a.second].name + ")";
  }
  return s;
}

}  // namespace digitus::trajectory
