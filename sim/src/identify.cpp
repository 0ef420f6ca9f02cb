#include "digitus/sim/identify.hpp"

namespace digitus::sim {

IdentifyResult identify_finger(const plant_sim::FingerParams& fp, const IdentifyExperiment& ex,
                               ident::Options opt) {
  const std::vector<double> excitation = ident::prbs(ex.prbs, ex.samples);
  IdentifyResult out;
  for (const auto posture : {plant_sim::Posture::kPalmPerpendicular, plant_sim::Posture::kPalmUp,
                             plant_sim::Posture::kPalmDown}) {
    plant_sim::Finger finger(fp, posture, ex.seed);
    finger.reset(ex.start_deg);
    std::vector<double> applied = excitation;  // the last value is logged, never applied
    std::size_t k = 0;
    const auto step = [&](double u) {
      const double y = finger.measured_deg();
      if ((y > ex.guard_high_deg && u > 0) || (y < ex.guard_low_deg && u < 0)) u = -u;
      applied[k++] = u;
      (void)finger.step(u, ex.ts);
      return finger.measured_deg();
    };
    ident::Dataset d = ident::run_experiment(excitation, ex.ts, step, finger.measured_deg());
    d.u = Eigen::Map<const Eigen::VectorXd>(applied.data(), static_cast<Eigen::Index>(applied.size()));
    d.name = "simulated finger, " + std::string(plant_sim::to_string(posture));
    out.logs[std::string(plant_sim::to_string(posture))] = d;
  }
  opt.integrating = true;
  if (opt.lowpass_hz == 0.0) opt.lowpass_hz = ex.lowpass_hz;
  out.report = ident::identify_all(out.logs.at(std::string(plant_sim::to_string(
                                       plant_sim::Posture::kPalmPerpendicular))),
                                   out.logs.at(std::string(plant_sim::to_string(
                                       plant_sim::Posture::kPalmUp))),
                                   opt);
  out.model = out.report.model();
  out.model.source["experiment"] = {{"excitation", "prbs"},
                                    {"levels_pct", {ex.prbs.low, ex.prbs.high}},
                                    {"register_length", ex.prbs.register_length},
                                    {"clock_period", ex.prbs.clock_period},
                                    {"samples", ex.samples},
                                    {"lowpass_hz", opt.lowpass_hz},
                                    {"identification", "palm_perpendicular"},
                                    {"validation", "palm_up"}};
  return out;
}

}  // namespace digitus::sim
