#include "digitus/sim/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "digitus/common/error.hpp"

namespace digitus::sim {

int Scenario::ticks() const { return static_cast<int>(std::lround(duration / ts)) + 1; }

std::vector<std::pair<int, int>> Scenario::phase_ticks() const {
  std::vector<std::pair<int, int>> out;
  const int n = ticks();
  double t_prev = 0.0;
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const Phase& p = phases[i];
    if (std::abs(p.t0 - t_prev) > 1e-9 || !(p.t1 > p.t0))
      throw ConfigError("scenario " + name + ": phase \"" + p.name + "\" spans [" +
                        std::to_string(p.t0) + ", " + std::to_string(p.t1) +
                        ") s; phases must be non-empty and follow each other from 0 s");
    const int first = static_cast<int>(std::lround(p.t0 / ts));
    const int last = i + 1 == phases.size() ? n : static_cast<int>(std::lround(p.t1 / ts));
    out.emplace_back(first, std::min(last, n));
    t_prev = p.t1;
  }
  if (!phases.empty() && std::abs(t_prev - duration) > 1e-9)
    throw ConfigError("scenario " + name + ": the phases end at " + std::to_string(t_prev) +
                      " s, the scenario at " + std::to_string(duration) + " s");
  return out;
}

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
  s.phases = {{"rest_start", 0.0, 2.5},
              {"ramp_up", 2.5, 3.5},
              {"hold", 3.5, 13.4},
              {"ramp_down", 13.4, 14.4},
              {"rest_end", 14.4, 16.0}};
  s.steady_hold = {"steady_hold", 4.5, 13.0};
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
