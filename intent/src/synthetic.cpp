#include "digitus/intent/synthetic.hpp"

#include <cmath>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::intent {

void SyntheticEmgConfig::validate() const {
  auto bad = [](const std::string& f, const std::string& rule) {
    throw ConfigError("synthetic EMG: " + f + " " + rule);
  };
  if (channels < 2) bad("channels", "must be >= 2");
  if (classes < 2) bad("classes", "must be >= 2");
  if (!(sample_rate_hz > 0)) bad("sample_rate_hz", "must be > 0");
  if (!(rest_level >= 0) || !(active_level > 0))
    bad("rest_level/active_level", "must be >= 0 / > 0");
  if (!(amplitude_variability >= 0)) bad("amplitude_variability", "must be >= 0");
  if (!(noise_rms >= 0)) bad("noise_rms", "must be >= 0");
  if (!std::isfinite(electrode_shift)) bad("electrode_shift", "must be finite");
}

SyntheticEmg::SyntheticEmg(const SyntheticEmgConfig& cfg) : cfg_(cfg), rng_(cfg.seed) {
  cfg_.validate();
  state_ = Eigen::MatrixXd::Zero(2, cfg_.channels);
}

Eigen::VectorXd SyntheticEmg::pattern(int label) const {
  const int ch = cfg_.channels;
  Eigen::VectorXd a = Eigen::VectorXd::Constant(ch, cfg_.rest_level);
  if (label <= 1 || label > cfg_.classes) return a;
  // Active class c = label - 2 of m = classes - 1: a main bump centred around the ring and a
  // weaker second bump (co-contraction), so no two classes share a pattern.
  const int m = cfg_.classes - 1, c = label - 2;
  const double centre = static_cast<double>(c) * ch / m + cfg_.electrode_shift;
  const double second = centre + ch / 2.0 + (c % 2 ? 1.0 : -1.0);
  const double width = 0.8 + 0.3 * (c % 3);
  for (int j = 0; j < ch; ++j) {
    auto bump = [&](double mu, double w) {
      double d = std::fmod(std::abs(j - mu), static_cast<double>(ch));
      d = std::min(d, ch - d);  // circular distance on the armband
      return std::exp(-d * d / (2.0 * w * w));
    };
    a[j] += cfg_.active_level * (bump(centre, width) + 0.4 * bump(second, 1.0));
  }
  return a;
}

void SyntheticEmg::generate(int label, Eigen::Index n, Eigen::Ref<Eigen::MatrixXd> out) {
  if (out.rows() != n || out.cols() != cfg_.channels) {
    throw ConfigError("synthetic EMG: output must be " + std::to_string(n) + " x " +
                      std::to_string(cfg_.channels));
  }
  if (label < 1 || label > cfg_.classes) {
    throw ConfigError("synthetic EMG: label " + std::to_string(label) + " outside 1.." +
                      std::to_string(cfg_.classes));
  }
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Per-segment amplitude factor, log-normal (effort varies between repetitions).
  const double factor = std::exp(cfg_.amplitude_variability * gauss(rng_));
  const Eigen::VectorXd amp = pattern(label) * factor;
  // AR(2) resonator x_t = a1 x_{t-1} + a2 x_{t-2} + e_t with poles r e^{+-j w}, normalised to
  // unit variance: a band-limited carrier like surface EMG (most power 50-150 Hz).
  const double fs = cfg_.sample_rate_hz, r = 0.7, w = 2.0 * M_PI * std::min(100.0, fs / 4) / fs;
  const double a1 = 2 * r * std::cos(w), a2 = -r * r;
  // Stationary variance of an AR(2) with unit innovation.
  const double var = (1 - a2) / ((1 + a2) * ((1 - a2) * (1 - a2) - a1 * a1));
  const double g = 1.0 / std::sqrt(var);
  for (Eigen::Index t = 0; t < n; ++t) {
    const double mod = 1.0 + 0.1 * std::sin(2.0 * M_PI * 1.5 * (t_ + t) / fs);  // slow tremor
    for (int c = 0; c < cfg_.channels; ++c) {
      const double x = a1 * state_(0, c) + a2 * state_(1, c) + gauss(rng_);
      state_(1, c) = state_(0, c);
      state_(0, c) = x;
      out(t, c) = amp[c] * mod * g * x + cfg_.noise_rms * gauss(rng_);
    }
  }
  t_ += static_cast<double>(n);
}

Recording SyntheticEmg::recording(const std::vector<std::pair<int, Eigen::Index>>& script) {
  Eigen::Index total = 0;
  for (const auto& s : script) total += s.second;
  Recording r;
  r.source = "synthetic";
  r.samples.resize(total, cfg_.channels);
  r.labels.resize(total);
  r.time_ms.resize(total);
  const double t0 = t_;
  Eigen::Index row = 0;
  for (const auto& [label, n] : script) {
    Eigen::MatrixXd block(n, cfg_.channels);
    generate(label, n, block);
    r.samples.middleRows(row, n) = block;
    r.labels.segment(row, n).setConstant(label);
    row += n;
  }
  for (Eigen::Index i = 0; i < total; ++i) r.time_ms[i] = (t0 + i) * 1000.0 / cfg_.sample_rate_hz;
  return r;
}

}  // namespace digitus::intent
