#pragma once
// Shared by the intent tests: separable synthetic EMG as feature rows.
#include <cstdint>

#include "digitus/intent/synthetic.hpp"
#include "digitus/intent/training.hpp"

namespace digitus::intent::testing {

inline Recording synthetic_recording(std::uint64_t seed, int reps = 2, Eigen::Index seg = 1000,
                                     double shift = 0.0) {
  SyntheticEmgConfig cfg;
  cfg.seed = seed;
  cfg.electrode_shift = shift;
  SyntheticEmg gen(cfg);
  std::vector<std::pair<int, Eigen::Index>> script;
  for (int r = 0; r < reps; ++r) {
    for (int label = 1; label <= cfg.classes; ++label) script.emplace_back(label, seg);
  }
  return gen.recording(script);
}

}  // namespace digitus::intent::testing
