#include "digitus/sim/scenario.hpp"

#include <cmath>

#include "digitus/common/error.hpp"

namespace digitus::sim {

int Scenario::ticks() const { return static_cast<int>(std::lround(duration / ts)) + 1; }

plant_sim::FingerParams Scenario::plant_params(const plant_sim::FingerParams& base) const {
  plant_sim::FingerParams p = base;
  p.mass_kg *= mass_scale;
  p.finger_inertia_kg_m2 *= mass_scale;
  p.coulomb_nm *= friction_scale;
  p.static_nm *= friction_scale;
  p.viscous_nm_s_per_rad *= friction_scale;
  if (noise_deg > 0) p.noise_deg = noise_deg;
  return p;
}

Scenario seed_ramp() {
  Scenario s;
  s.name = "seed-ramp";
  s.description = "paper section 4.2: 0->100 deg ramp 2.5-3.5 s, 100->0 ramp 13.4-14.4 s";
  s.reference.points = {{0.0, 0.0}, {2.5, 0.0}, {3.5, 100.0}, {13.4, 100.0}, {14.4, 0.0}};
  return s;
}

std::vector<std::string> scenario_names() {
  return {"seed-ramp",        "seed-ramp-palm-up", "seed-ramp-palm-down",
          "load-disturbance", "model-mismatch",    "noise"};
}

Scenario make_scenario(const std::string& name) {
  Scenario s = seed_ramp();
  if (name == "seed-ramp") return s;
  s.name = name;
  if (name == "seed-ramp-palm-up") {
    s.posture = plant_sim::Posture::kPalmUp;
    s.description += "; palm up";
  } else if (name == "seed-ramp-palm-down") {
    s.posture = plant_sim::Posture::kPalmDown;
    s.description += "; palm down";
  } else if (name == "load-disturbance") {
    // A held object pushes the finger open while it holds at 100 deg.
    s.load_time = 7.0;
    s.load_nm = -0.15;
    s.description += "; -0.15 Nm load at the shaft from 7 s";
  } else if (name == "model-mismatch") {
    s.mass_scale = 2.0;
    s.friction_scale = 2.0;
    s.description += "; plant with twice the finger mass/inertia and twice the friction";
  } else if (name == "noise") {
    s.noise_deg = 0.5;
    s.move_threshold = 3.0;  // well above the noise, so that lead measures motion
    s.description += "; 0.5 deg encoder-angle noise";
  } else {
    std::string allowed;
    for (const auto& n : scenario_names()) allowed += (allowed.empty() ? "" : ", ") + n;
    throw ConfigError("unknown scenario \"" + name + "\"; allowed: " + allowed);
  }
  return s;
}

}  // namespace digitus::sim
