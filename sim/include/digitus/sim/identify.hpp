#pragma once
// The paper's identification protocol (sections 3.2, 4.1) on the simulated finger: PRBS at
// +-20 % duty in the three postures, logged as t,u,y; identify on the palm-perpendicular run,
// validate on the palm-up run; the Table-1 comparison; the model the GPC is designed on.
#include <map>
#include <string>

#include "digitus/controller/carima.hpp"
#include "digitus/ident/excitation.hpp"
#include "digitus/ident/identify.hpp"
#include "digitus/plant_sim/finger.hpp"

namespace digitus::sim {

struct IdentifyExperiment {
  double ts = 0.01;         ///< s, the controller's sample time
  int samples = 3000;       ///< per posture (30 s at 10 ms)
  double start_deg = 55.0;  ///< mid-range start
  /// The finger is type 1: an open-loop PRBS makes its position wander. Like an experimenter
  /// guarding the end stops, the runner flips the sign of the excitation when the finger is
  /// outside [guard_low, guard_high] and the excitation would push it further out. The applied
  /// (logged) input stays a +-20 % binary signal.
  double guard_low_deg = 20.0, guard_high_deg = 90.0;
  ident::PrbsOptions prbs = [] {
    ident::PrbsOptions p;
    p.register_length = 10;
    p.clock_period = 3;  // 30 ms bits: excites the ~30 ms mechanical time constant
    p.low = -20.0;
    p.high = 20.0;
    p.seed = 0x2A5;
    return p;
  }();
  std::uint64_t seed = 1;  ///< plant noise seed
  /// Zero-phase low-pass of u and y before estimation (paper section 4.1.2 preprocessing):
  /// increments of a position quantized to 1.44 deg are mostly quantization noise at 10 ms
  /// (a finger at 20 % duty moves ~0.4 deg per sample); without it every fit is below 10 %.
  double lowpass_hz = 10.0;
};

struct IdentifyResult {
  std::map<std::string, ident::Dataset> logs;  ///< posture name -> t,u,y log
  ident::Report report;
  controller::CarimaModel model;  ///< the selected model (integrating)
};

/// Runs the three experiments and the method comparison (opt.integrating is forced on).
IdentifyResult identify_finger(const plant_sim::FingerParams& fp, const IdentifyExperiment& ex,
                               ident::Options opt = {});

}  // namespace digitus::sim
