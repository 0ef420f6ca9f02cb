#pragma once
// Synthetic surface EMG for tests and the demo: each class activates the armband's channels
// with its own spatial pattern (Gaussian bumps around the ring of electrodes); the signal is
// band-limited Gaussian noise (an AR(2) resonator, peak near 100 Hz at 1 kHz) times that
// amplitude, with per-segment amplitude variability, additive sensor noise and an optional
// electrode shift (the pattern rotated by a fraction of a channel spacing). Seeded.
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "digitus/intent/recording.hpp"

namespace digitus::intent {

struct SyntheticEmgConfig {
  int channels = 8;
  int classes = 6;  ///< labels 1..classes; label 1 is rest
  double sample_rate_hz = 1000.0;
  double rest_level = 0.05;            ///< amplitude of every channel at rest
  double active_level = 1.0;           ///< peak amplitude of an active pattern
  double amplitude_variability = 0.2;  ///< sd of the log of the per-segment amplitude factor
  double noise_rms = 0.02;             ///< additive white sensor noise
  double electrode_shift = 0.0;        ///< rotation of the patterns, in channel spacings
  std::uint64_t seed = 1;
  /// Throws ConfigError naming the field.
  void validate() const;
};

class SyntheticEmg {
 public:
  explicit SyntheticEmg(const SyntheticEmgConfig& cfg = {});
  /// Mean amplitude (RMS) of each channel for a label (1..classes).
  [[nodiscard]] Eigen::VectorXd pattern(int label) const;
  /// n samples of one gesture into out (n x channels), continuing the generator's state.
  void generate(int label, Eigen::Index n, Eigen::Ref<Eigen::MatrixXd> out);
  /// A labelled recording from a script of (label, samples) segments.
  Recording recording(const std::vector<std::pair<int, Eigen::Index>>& script);
  [[nodiscard]] const SyntheticEmgConfig& config() const noexcept { return cfg_; }

 private:
  SyntheticEmgConfig cfg_;
  std::mt19937_64 rng_;
  Eigen::MatrixXd state_;  // 2 x channels: AR(2) memory
  double t_ = 0.0;         // samples generated (time stamps)
};

}  // namespace digitus::intent
