#include "digitus/plant_sim/params.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"

namespace digitus::plant_sim {
namespace {

struct DoubleField {
  const char* key;
  double FingerParams::*ptr;
  double lo, hi;
  const char* unit;
};

// The per-finger numeric keys of the YAML file and their allowed ranges. The supply and
// step fields are hand-wide (HandParams) and listed separately.
constexpr DoubleField kFingerFields[] = {
    {"resistance_ohm", &FingerParams::resistance_ohm, 0.1, 100.0, "ohm"},
    {"inductance_h", &FingerParams::inductance_h, 1e-6, 0.1, "H"},
    {"torque_constant_nm_per_a", &FingerParams::torque_constant_nm_per_a, 1e-4, 1.0, "N m/A"},
    {"back_emf_v_s_per_rad", &FingerParams::back_emf_v_s_per_rad, 1e-4, 1.0, "V s/rad"},
    {"rotor_inertia_kg_m2", &FingerParams::rotor_inertia_kg_m2, 1e-10, 1e-3, "kg m^2"},
    {"gear_ratio", &FingerParams::gear_ratio, 1.0, 5000.0, ""},
    {"gear_efficiency", &FingerParams::gear_efficiency, 0.05, 1.0, ""},
    {"linkage_nonlinearity", &FingerParams::linkage_nonlinearity, 0.0, 0.9, ""},
    {"mass_kg", &FingerParams::mass_kg, 0.0, 1.0, "kg"},
    {"com_distance_m", &FingerParams::com_distance_m, 0.0, 0.3, "m"},
    {"finger_inertia_kg_m2", &FingerParams::finger_inertia_kg_m2, 0.0, 1e-2, "kg m^2"},
    {"viscous_nm_s_per_rad", &FingerParams::viscous_nm_s_per_rad, 0.0, 10.0, "N m s/rad"},
    {"coulomb_nm", &FingerParams::coulomb_nm, 0.0, 10.0, "N m"},
    {"static_nm", &FingerParams::static_nm, 0.0, 10.0, "N m"},
    {"min_deg", &FingerParams::min_deg, -90.0, 90.0, "deg"},
    {"max_deg", &FingerParams::max_deg, -90.0, 360.0, "deg"},
    {"noise_deg", &FingerParams::noise_deg, 0.0, 10.0, "deg"},
};
constexpr double kBatteryLo = 1.0, kBatteryHi = 48.0;
constexpr double kSupplyRLo = 0.0, kSupplyRHi = 10.0;
constexpr double kStepLo = 1e-6, kStepHi = 1e-3;  // at least 1 kHz
constexpr int kCprLo = 1, kCprHi = 1000000;

std::string fmt(double x) {
  // Shortest text that reads back to the same double.
  char buf[40];
  if (x == std::floor(x) && std::fabs(x) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) {
      break;
    }
  }
  return buf;
}

void check_range(const std::string& name, double x, double lo, double hi, const char* unit) {
  if (!(x >= lo && x <= hi)) {
    std::string u = (unit && *unit) ? std::string(" ") + unit : std::string();
    throw ConfigError(name + " = " + fmt(x) + " is out of range; allowed [" + fmt(lo) + ", " +
                      fmt(hi) + "]" + u);
  }
}

void validate_finger(const FingerParams& p, const std::string& prefix) {
  check_range(prefix + "battery_v", p.battery_v, kBatteryLo, kBatteryHi, "V");
  check_range(prefix + "supply_resistance_ohm", p.supply_resistance_ohm, kSupplyRLo, kSupplyRHi,
              "ohm");
  check_range(prefix + "step_s", p.step_s, kStepLo, kStepHi, "s");
  for (const auto& f : kFingerFields) {
    check_range(prefix + f.key, p.*f.ptr, f.lo, f.hi, f.unit);
  }
  if (p.counts_per_turn < kCprLo || p.counts_per_turn > kCprHi) {
    throw ConfigError(prefix + "counts_per_turn = " + std::to_string(p.counts_per_turn) +
                      " is out of range; allowed [1, 1000000]");
  }
  if (p.static_nm < p.coulomb_nm) {
    throw ConfigError(prefix + "static_nm = " + fmt(p.static_nm) + " must be >= coulomb_nm = " +
                      fmt(p.coulomb_nm) + " (stiction is at least the sliding friction)");
  }
  if (!(p.max_deg >= p.min_deg + 1.0)) {
    throw ConfigError(prefix + "max_deg = " + fmt(p.max_deg) +
                      " must be >= min_deg + 1 = " + fmt(p.min_deg + 1.0));
  }
}

FingerParams finger_default(std::size_t id) {
  // Per-finger geometry of a 3D-printed adult-size hand (docs/plant_sim.md); the moving
  // phalanges as a uniform rod: J = 4/3 m l_c^2.
  FingerParams p;
  switch (id) {
    case 0:  // thumb (two phalanges)
      p.mass_kg = 0.025, p.com_distance_m = 0.030, p.finger_inertia_kg_m2 = 3.0e-5;
      p.max_deg = 90.0;
      break;
    case 1:  // index
      break;
    case 2:  // middle
      p.mass_kg = 0.022, p.com_distance_m = 0.045, p.finger_inertia_kg_m2 = 5.9e-5;
      break;
    case 3:  // ring
      p.mass_kg = 0.020, p.com_distance_m = 0.042, p.finger_inertia_kg_m2 = 4.7e-5;
      break;
    case 4:  // little
      p.mass_kg = 0.015, p.com_distance_m = 0.032, p.finger_inertia_kg_m2 = 2.0e-5;
      p.max_deg = 100.0;
      break;
    default:  // thumb_abduction: the whole thumb swings in the palm plane
      p.motion = Motion::kAbduction;
      p.mass_kg = 0.035, p.com_distance_m = 0.035, p.finger_inertia_kg_m2 = 5.7e-5;
      p.max_deg = 90.0;
      break;
  }
  return p;
}

std::string at(const std::string& where, const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? where + ":" + std::to_string(m.line + 1) : where;
}

double read_double(const YAML::Node& n, const std::string& where, const std::string& key) {
  if (!n.IsScalar()) {
    throw ConfigError(at(where, n) + ": " + key + " must be a number");
  }
  const std::string& s = n.Scalar();
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0') {
    throw ConfigError(at(where, n) + ": " + key + " must be a number, got '" + s + "'");
  }
  return x;
}

template <class F>
void with_context(const std::string& loc, F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    throw ConfigError(loc + ": " + e.what());
  }
}

void parse_finger(const YAML::Node& node, const std::string& where, const std::string& prefix,
                  FingerParams& p) {
  if (!node.IsMap()) {
    throw ConfigError(at(where, node) + ": " + prefix + " must be a map");
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const std::string name = prefix + "." + key;
    const std::string loc = at(where, kv.first);
    if (key == "motion") {
      with_context(loc, [&] {
        if (!kv.second.IsScalar()) {
          throw ConfigError(name + " must be flexion or abduction");
        }
        p.motion = parse_motion(kv.second.Scalar());
      });
      continue;
    }
    if (key == "counts_per_turn") {
      const double x = read_double(kv.second, where, name);
      if (x != std::floor(x) || !(x >= kCprLo && x <= kCprHi)) {
        throw ConfigError(loc + ": " + name + " = " + fmt(x) +
                          " must be an integer in [1, 1000000]");
      }
      p.counts_per_turn = static_cast<int>(x);
      continue;
    }
    bool found = false;
    for (const auto& f : kFingerFields) {
      if (key != f.key) {
        continue;
      }
      found = true;
      const double x = read_double(kv.second, where, name);
      with_context(loc, [&] { check_range(name, x, f.lo, f.hi, f.unit); });
      p.*f.ptr = x;
    }
    if (!found) {
      std::string allowed = "motion, counts_per_turn";
      for (const auto& f : kFingerFields) {
        allowed += std::string(", ") + f.key;
      }
      throw ConfigError(loc + ": unknown key " + name + "; allowed: " + allowed);
    }
  }
}

HandParams parse_root(const YAML::Node& root, const std::string& where) {
  HandParams h = default_hand_params();
  if (root.IsNull()) {
    return h;  // empty file: all defaults
  }
  if (!root.IsMap()) {
    throw ConfigError(where + ": the top level must be a map");
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    const std::string loc = at(where, kv.first);
    if (key == "battery_v") {
      h.battery_v = read_double(kv.second, where, key);
      with_context(loc, [&] { check_range(key, h.battery_v, kBatteryLo, kBatteryHi, "V"); });
    } else if (key == "supply_resistance_ohm") {
      h.supply_resistance_ohm = read_double(kv.second, where, key);
      with_context(
          loc, [&] { check_range(key, h.supply_resistance_ohm, kSupplyRLo, kSupplyRHi, "ohm"); });
    } else if (key == "step_s") {
      h.step_s = read_double(kv.second, where, key);
      with_context(loc, [&] { check_range(key, h.step_s, kStepLo, kStepHi, "s"); });
    } else if (key == "posture") {
      with_context(loc, [&] {
        if (!kv.second.IsScalar()) {
          throw ConfigError("posture must be a name");
        }
        h.posture = parse_posture(kv.second.Scalar());
      });
    } else if (key == "fingers") {
      if (!kv.second.IsMap()) {
        throw ConfigError(loc + ": fingers must be a map of DoF names");
      }
      for (const auto& fk : kv.second) {
        const std::string fname = fk.first.Scalar();
        std::size_t id = 0;
        with_context(at(where, fk.first), [&] { id = finger_id(fname); });
        parse_finger(fk.second, where, "fingers." + fname, h.fingers[id]);
      }
    } else {
      throw ConfigError(loc + ": unknown key " + key +
                        "; allowed: battery_v, supply_resistance_ohm, step_s, posture, fingers");
    }
  }
  for (auto& f : h.fingers) {
    f.battery_v = h.battery_v;
    f.supply_resistance_ohm = h.supply_resistance_ohm;
    f.step_s = h.step_s;
  }
  with_context(where, [&] { h.validate(); });
  return h;
}

}  // namespace

std::string_view to_string(Posture p) {
  switch (p) {
    case Posture::kPalmUp:
      return "palm_up";
    case Posture::kPalmDown:
      return "palm_down";
    case Posture::kPalmPerpendicular:
      return "palm_perpendicular";
  }
  return "unknown";
}

Posture parse_posture(std::string_view name) {
  if (name == "palm_up") {
    return Posture::kPalmUp;
  }
  if (name == "palm_down") {
    return Posture::kPalmDown;
  }
  if (name == "palm_perpendicular") {
    return Posture::kPalmPerpendicular;
  }
  throw ConfigError("posture '" + std::string(name) +
                    "' is unknown; allowed: palm_up, palm_down, palm_perpendicular");
}

std::string_view to_string(Motion m) { return m == Motion::kFlexion ? "flexion" : "abduction"; }

Motion parse_motion(std::string_view name) {
  if (name == "flexion") {
    return Motion::kFlexion;
  }
  if (name == "abduction") {
    return Motion::kAbduction;
  }
  throw ConfigError("motion '" + std::string(name) + "' is unknown; allowed: flexion, abduction");
}

void FingerParams::validate() const { validate_finger(*this, "FingerParams."); }

void HandParams::validate() const {
  check_range("battery_v", battery_v, kBatteryLo, kBatteryHi, "V");
  check_range("supply_resistance_ohm", supply_resistance_ohm, kSupplyRLo, kSupplyRHi, "ohm");
  check_range("step_s", step_s, kStepLo, kStepHi, "s");
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    validate_finger(fingers[i], "fingers." + std::string(kFingerNames[i]) + ".");
  }
}

bool operator==(const FingerParams& a, const FingerParams& b) {
  for (const auto& f : kFingerFields) {
    if (a.*f.ptr != b.*f.ptr) {
      return false;
    }
  }
  return a.battery_v == b.battery_v && a.supply_resistance_ohm == b.supply_resistance_ohm &&
         a.step_s == b.step_s && a.motion == b.motion && a.counts_per_turn == b.counts_per_turn;
}

bool operator==(const HandParams& a, const HandParams& b) {
  return a.fingers == b.fingers && a.battery_v == b.battery_v &&
         a.supply_resistance_ohm == b.supply_resistance_ohm && a.step_s == b.step_s &&
         a.posture == b.posture;
}

HandParams default_hand_params() {
  HandParams h;
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    h.fingers[i] = finger_default(i);
    h.fingers[i].battery_v = h.battery_v;
    h.fingers[i].supply_resistance_ohm = h.supply_resistance_ohm;
    h.fingers[i].step_s = h.step_s;
  }
  return h;
}

HandParams ability_hand_params() {
  HandParams h = default_hand_params();
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    FingerParams& f = h.fingers[i];
    const bool rotator = i == 5;  // thumb_abduction = the thumb rotator
    // ICD: 649:1 worm gears on the five flexions, 162.45:1 on the rotator.
    f.gear_ratio = rotator ? 162.45 : 649.0;
    // Estimates: Kt = Ke = 3 mV s/rad behind the 649:1 worm gear keeps a flexion's no-load
    // speed near the default finger's (K about 2.1 deg/s per % duty, the real hand closes in a
    // few tenths of a second); 12 mV s/rad behind the rotator's 162.45:1 gives it the same
    // linearised K and c (docs/hardware.md), so one design model serves all six DoF as on the
    // default hand. The real rotator is faster: identify it before tuning a real hand.
    const double k = rotator ? 12e-3 : 3e-3;
    f.torque_constant_nm_per_a = k;
    f.back_emf_v_s_per_rad = k;
    // The API's position unit, 150/32767 deg, as the encoder's quantum.
    f.counts_per_turn = 78641;
  }
  return h;
}

HandParams parse_hand_params(const std::string& yaml_text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FileError(where + ":" + std::to_string(e.mark.line + 1) +
                    ": YAML syntax error: " + e.msg);
  }
  return parse_root(root, where);
}

HandParams load_hand_params(const std::string& yaml_path) {
  std::ifstream in(yaml_path);
  if (!in) {
    throw FileError(yaml_path + ": cannot open the hand parameter file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_hand_params(ss.str(), yaml_path);
}

std::string to_yaml(const HandParams& p) {
  std::ostringstream o;
  o << "battery_v: " << fmt(p.battery_v) << "  # V\n";
  o << "supply_resistance_ohm: " << fmt(p.supply_resistance_ohm) << "  # ohm\n";
  o << "step_s: " << fmt(p.step_s) << "  # s\n";
  o << "posture: " << to_string(p.posture) << "\n";
  o << "fingers:\n";
  for (std::size_t i = 0; i < kNumFingers; ++i) {
    const auto& f = p.fingers[i];
    o << "  " << kFingerNames[i] << ":\n";
    o << "    motion: " << to_string(f.motion) << "\n";
    for (const auto& fd : kFingerFields) {
      o << "    " << fd.key << ": " << fmt(f.*fd.ptr);
      if (*fd.unit) {
        o << "  # " << fd.unit;
      }
      o << "\n";
    }
    o << "    counts_per_turn: " << f.counts_per_turn << "\n";
  }
  return o.str();
}

}  // namespace digitus::plant_sim
