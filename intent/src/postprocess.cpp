#include "digitus/intent/postprocess.hpp"

#include <algorithm>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::intent {

MajorityVote::MajorityVote(int n, int n_classes)
    : n_(n),
      n_classes_(n_classes),
      ring_(static_cast<std::size_t>(std::max(n, 1)), -1),
      counts_(static_cast<std::size_t>(std::max(n_classes, 1)), 0) {
  if (n < 1) throw ConfigError("vote window must be >= 1, got " + std::to_string(n));
  if (n_classes < 1) throw ConfigError("vote: n_classes must be >= 1");
}

int MajorityVote::push(int cls) noexcept {
  if (cls < 0 || cls >= n_classes_) return cls;
  const auto h = static_cast<std::size_t>(head_);
  if (filled_ == n_) --counts_[static_cast<std::size_t>(ring_[h])];
  ring_[h] = cls;
  ++counts_[static_cast<std::size_t>(cls)];
  head_ = (head_ + 1) % n_;
  filled_ = std::min(filled_ + 1, n_);
  // The most frequent class; ties go to the most recent of the tied classes.
  int best = cls, best_count = counts_[static_cast<std::size_t>(cls)];
  for (int back = 1; back < filled_; ++back) {
    const int c = ring_[static_cast<std::size_t>((head_ - 1 - back + 2 * n_) % n_)];
    if (counts_[static_cast<std::size_t>(c)] > best_count) {
      best = c;
      best_count = counts_[static_cast<std::size_t>(c)];
    }
  }
  return best;
}

void MajorityVote::reset() noexcept {
  std::fill(ring_.begin(), ring_.end(), -1);
  std::fill(counts_.begin(), counts_.end(), 0);
  head_ = filled_ = 0;
}

OnsetDetector::OnsetDetector(double on, double off, int hold) : on_(on), off_(off), hold_(hold) {
  if (off > on) throw ConfigError("onset: off threshold must be <= on threshold");
  if (hold < 1) throw ConfigError("onset: hold must be >= 1 window");
}

bool OnsetDetector::update(double activity) noexcept {
  const bool crossing = active_ ? activity < off_ : activity >= on_;
  streak_ = crossing ? streak_ + 1 : 0;
  if (streak_ >= hold_) {
    active_ = !active_;
    streak_ = 0;
  }
  return active_;
}

void OnsetDetector::reset() noexcept {
  active_ = false;
  streak_ = 0;
}

}  // namespace digitus::intent
