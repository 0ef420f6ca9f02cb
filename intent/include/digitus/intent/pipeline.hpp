#pragma once
// The per-window classification path a node wraps: push EMG samples; every window increment it
// extracts features, classifies and post-processes, and may return a decision.
// Everything is allocated in the constructor; push() never allocates and never throws.
// A node receiving frames of several samples calls push() once per sample (a frame longer
// than the increment can complete more than one window).
#include <cstddef>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "digitus/intent/grasp_map.hpp"
#include "digitus/intent/model_file.hpp"
#include "digitus/intent/postprocess.hpp"
#include "digitus/intent/window.hpp"

namespace digitus::intent {

struct PipelineConfig {
  double reject_below = 0.0;  ///< confidence threshold (0 = never reject)
  int vote_window = 1;  ///< majority vote over the last n accepted classified windows (1 = off)
  /// Onset detection on the mean normalised MAV over channels; <= 0 disables it. When
  /// inactive the decision is the rest label without classifying.
  double onset_on = 0.0;
  double onset_off = 0.0;
  int onset_hold = 1;
  /// Throws ConfigError naming the field.
  void validate() const;
};

/// What push() did.
enum class PipelineStatus {
  kCollecting,  ///< no window completed by this sample
  kDecision,    ///< a window was classified; `out` holds the (voted) decision
  kNoChange,    ///< a window was classified but rejected; `out` holds the previous decision
  kBadSample,   ///< wrong channel count or non-finite value; the sample was dropped
};
const char* to_string(PipelineStatus s) noexcept;

/// One classification result.
struct Decision {
  int label = 0;             ///< user class label
  int class_index = -1;      ///< index into the model's classes
  int grasp = -1;            ///< Grasp id from the map, -1 when unmapped or no map
  double confidence = 0.0;   ///< the classifier's score of the chosen class (1 for onset rest)
  bool at_rest = false;      ///< decided by the onset detector
  std::uint64_t sample = 0;  ///< index of the window's last sample
};

class IntentPipeline {
 public:
  /// Takes the model; throws ModelError / ConfigError on an invalid model or config.
  IntentPipeline(IntentModel model, PipelineConfig cfg = {},
                 std::optional<GraspMap> grasps = std::nullopt);
  /// Pushes one sample of n channel values.
  [[nodiscard]] PipelineStatus push(const float* sample, std::size_t n, Decision& out) noexcept;
  [[nodiscard]] PipelineStatus push(const double* sample, std::size_t n, Decision& out) noexcept;
  /// Classifies one raw window (length x channels) directly, without post-processing; for
  /// benchmarks and tests. Returns the class index; scores() holds the classifier output.
  [[nodiscard]] int classify_window(const Window& raw) noexcept;
  [[nodiscard]] const Eigen::VectorXd& scores() const noexcept { return scores_; }
  [[nodiscard]] const IntentModel& model() const noexcept { return model_; }
  void reset() noexcept;

 private:
  template <class T>
  PipelineStatus push_impl(const T* sample, std::size_t n, Decision& out) noexcept;
  PipelineStatus decide(Decision& out) noexcept;
  int classify_scaled(const Window& w) noexcept;

  IntentModel model_;
  PipelineConfig cfg_;
  std::optional<GraspMap> grasps_;
  FeatureExtractor fx_;
  SlidingWindow window_;
  Window scaled_;
  Eigen::VectorXd features_, scores_;
  ConfidenceRejector rejector_;
  MajorityVote vote_;
  OnsetDetector onset_;
  int rest_index_ = -1;
  Decision last_;
  bool have_last_ = false;
};

}  // namespace digitus::intent
