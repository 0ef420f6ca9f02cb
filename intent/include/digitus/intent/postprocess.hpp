#pragma once
// Post-processing of per-window decisions (Scheme & Englehart 2011 for rejection; Englehart &
// Hudgins 2003 for majority vote): confidence rejection, majority vote, rest/onset detection.
// Every class here is sized at construction and never allocates or throws afterwards.
#include <vector>

namespace digitus::intent {

/// Majority vote over the last n accepted decisions. Ties go to the most recent tied class.
class MajorityVote {
 public:
  MajorityVote(int n, int n_classes);
  /// Adds a decision (class index) and returns the current majority.
  [[nodiscard]] int push(int cls) noexcept;
  void reset() noexcept;
  [[nodiscard]] int window() const noexcept { return n_; }

 private:
  int n_, n_classes_;
  std::vector<int> ring_, counts_;
  int head_ = 0, filled_ = 0;
};

/// Rest/onset detector on a scalar activity (e.g. the mean MAV over channels), with
/// hysteresis: becomes active when activity >= on, inactive when activity < off (off <= on),
/// after `hold` consecutive windows beyond the threshold.
class OnsetDetector {
 public:
  OnsetDetector(double on, double off, int hold = 1);
  /// Returns true while the user is active (not at rest).
  [[nodiscard]] bool update(double activity) noexcept;
  void reset() noexcept;
  [[nodiscard]] bool active() const noexcept { return active_; }

 private:
  double on_, off_;
  int hold_, streak_ = 0;
  bool active_ = false;
};

/// Confidence rejection: a decision whose confidence is below the threshold becomes
/// "no change" (the previous output stands).
struct ConfidenceRejector {
  double threshold = 0.0;
  [[nodiscard]] bool accept(double confidence) const noexcept { return confidence >= threshold; }
};

}  // namespace digitus::intent
