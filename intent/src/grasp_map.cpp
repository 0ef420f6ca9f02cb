#include "digitus/intent/grasp_map.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"

namespace digitus::intent {
namespace {
constexpr const char* kNames[kGraspCount] = {"open",  "power",   "spherical", "tripod",
                                             "pinch", "lateral", "hook",      "point"};
std::string allowed() {
  std::string s;
  for (const char* n : kNames) s += std::string(s.empty() ? "" : ", ") + n;
  return s + " (rest = open)";
}
}  // namespace

const char* grasp_name(Grasp g) noexcept {
  const int i = static_cast<int>(g);
  return i >= 0 && i < kGraspCount ? kNames[i] : "unknown";
}

std::optional<Grasp> grasp_from_name(const std::string& name) {
  if (name == "rest") return Grasp::kOpen;
  for (int i = 0; i < kGraspCount; ++i) {
    if (name == kNames[i]) return static_cast<Grasp>(i);
  }
  return std::nullopt;
}

GraspMap::GraspMap(std::vector<GestureEntry> entries) : entries_(std::move(entries)) {
  std::set<int> seen;
  for (const auto& e : entries_) {
    if (!seen.insert(e.label).second) {
      throw ConfigError("grasp map: label " + std::to_string(e.label) + " appears twice");
    }
  }
}

GraspMap GraspMap::from_yaml(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": not valid YAML: " + e.what());
  }
  const YAML::Node list = root["gestures"];
  if (!list || !list.IsSequence()) {
    throw ConfigError(where + ": expected a sequence \"gestures\" of {label, gesture, grasp}");
  }
  std::vector<GestureEntry> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string at = where + ": gestures[" + std::to_string(i) + "]";
    if (!n.IsMap() || !n["label"] || !n["grasp"]) {
      throw ConfigError(at + ": needs fields label (integer) and grasp (" + allowed() + ")");
    }
    GestureEntry e;
    try {
      e.label = n["label"].as<int>();
      e.gesture = n["gesture"] ? n["gesture"].as<std::string>() : std::string();
      const auto g = n["grasp"].as<std::string>();
      const auto grasp = grasp_from_name(g);
      if (!grasp)
        throw ConfigError(at + ".grasp: unknown grasp \"" + g + "\"; allowed: " + allowed());
      e.grasp = *grasp;
    } catch (const YAML::Exception& ex) {
      throw ConfigError(at + ": " + ex.what());
    }
    out.push_back(e);
  }
  try {
    return GraspMap(std::move(out));
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": " + e.what());
  }
}

GraspMap GraspMap::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError("cannot open grasp map \"" + path + "\"");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_yaml(ss.str(), path);
}

GraspMap GraspMap::uci_default() {
  return GraspMap({{1, "rest", Grasp::kOpen},
                   {2, "fist", Grasp::kPower},
                   {3, "wrist_flexion", Grasp::kTripod},
                   {4, "wrist_extension", Grasp::kLateral},
                   {5, "radial_deviation", Grasp::kPinch},
                   {6, "ulnar_deviation", Grasp::kHook},
                   {7, "extended_palm", Grasp::kPoint}});
}

std::optional<Grasp> GraspMap::grasp_for(int label) const noexcept {
  for (const auto& e : entries_) {
    if (e.label == label) return e.grasp;
  }
  return std::nullopt;
}

std::optional<int> GraspMap::rest_label() const noexcept {
  for (const auto& e : entries_) {
    if (e.gesture == "rest") return e.label;
  }
  return std::nullopt;
}

}  // namespace digitus::intent
