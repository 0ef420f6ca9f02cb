#include "digitus/intent/window.hpp"

#include <cmath>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::intent {

void WindowConfig::validate() const {
  if (length < 2) {
    throw ConfigError("window.length must be >= 2 samples, got " + std::to_string(length));
  }
  if (increment < 1) {
    throw ConfigError("window.increment must be >= 1 sample, got " + std::to_string(increment));
  }
  if (channels < 1) {
    throw ConfigError("window.channels must be >= 1, got " + std::to_string(channels));
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw ConfigError("window.sample_rate_hz must be a positive number, got " +
                      std::to_string(sample_rate_hz));
  }
}

ChannelScale ChannelScale::fit(const Eigen::Ref<const Eigen::MatrixXd>& samples) {
  ChannelScale s;
  s.scale = Eigen::VectorXd::Ones(samples.cols());
  if (samples.rows() == 0) return s;
  for (Eigen::Index c = 0; c < samples.cols(); ++c) {
    const double r = std::sqrt(samples.col(c).squaredNorm() / static_cast<double>(samples.rows()));
    if (r > 0.0 && std::isfinite(r)) s.scale[c] = 1.0 / r;
  }
  return s;
}

SlidingWindow::SlidingWindow(const WindowConfig& cfg) : cfg_(cfg) {
  cfg_.validate();
  ring_ = Eigen::MatrixXd::Zero(cfg_.length, cfg_.channels);
  window_ = Window::Zero(cfg_.length, cfg_.channels);
}

void SlidingWindow::reset() noexcept {
  head_ = 0;
  seen_ = 0;
  since_last_ = 0;
}

template <class T>
bool SlidingWindow::push_impl(const T* sample, const Eigen::VectorXd& scale) noexcept {
  const bool scaled = scale.size() == cfg_.channels;
  for (int c = 0; c < cfg_.channels; ++c) {
    const double v = static_cast<double>(sample[c]);
    ring_(head_, c) = scaled ? v * scale[c] : v;
  }
  head_ = (head_ + 1) % cfg_.length;
  ++seen_;
  ++since_last_;
  if (seen_ < static_cast<std::size_t>(cfg_.length)) return false;
  // The first window completes at sample `length`, then one every `increment` samples.
  if (seen_ > static_cast<std::size_t>(cfg_.length) && since_last_ < cfg_.increment) return false;
  since_last_ = 0;
  // Unroll the ring: rows head_..end are the oldest.
  const int older = cfg_.length - head_;
  window_.topRows(older) = ring_.bottomRows(older);
  if (head_ > 0) window_.bottomRows(head_) = ring_.topRows(head_);
  return true;
}

bool SlidingWindow::push(const double* sample, const Eigen::VectorXd& scale) noexcept {
  return push_impl(sample, scale);
}
bool SlidingWindow::push(const float* sample, const Eigen::VectorXd& scale) noexcept {
  return push_impl(sample, scale);
}

std::vector<Segment> label_segments(const Eigen::VectorXi& labels) {
  std::vector<Segment> out;
  Eigen::Index i = 0;
  while (i < labels.size()) {
    Eigen::Index j = i + 1;
    while (j < labels.size() && labels[j] == labels[i]) ++j;
    out.push_back({i, j, labels[i]});
    i = j;
  }
  return out;
}

std::vector<Eigen::Index> window_starts(const Segment& s, const WindowConfig& cfg) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index b = s.begin; b + cfg.length <= s.end; b += cfg.increment) out.push_back(b);
  return out;
}

}  // namespace digitus::intent
