#pragma once
// Offline training: recordings -> windows -> features -> a fitted IntentModel; k-fold
// cross-validation. Allocates and throws freely (never on the per-window path).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "digitus/intent/model_file.hpp"
#include "digitus/intent/recording.hpp"

namespace digitus::intent {

/// Raw feature rows with their labels.
struct FeatureData {
  Eigen::MatrixXd x;         ///< windows x features (unstandardised)
  Eigen::VectorXi labels;    ///< user label per window
  Eigen::VectorXi segment;   ///< index of the constant-label segment the window comes from
  Eigen::VectorXi position;  ///< window index inside its segment (0, 1, ...)
};

struct TrainOptions {
  WindowConfig window;
  std::string feature_set = "htd";
  FeatureParams feature_params;
  bool normalise_channels = true;  ///< fit ChannelScale (1/RMS) on the training samples
  std::string classifier = "lda";
  std::uint64_t seed = 1;
  int drop_label = 0;  ///< label of unmarked samples (UCI class 0)
};

/// Per-channel scale fitted on the labelled samples (label != drop) of all recordings.
ChannelScale fit_channel_scale(const std::vector<Recording>& recs, int drop_label);
/// Windows inside constant-label segments (label != drop) -> features, scaled by `scale`.
/// Throws DataError when a recording has another channel count than the extractor.
FeatureData featurize(const std::vector<Recording>& recs, const WindowConfig& window,
                      const FeatureExtractor& fx, const ChannelScale& scale, int drop_label);
/// Fits the standardisation and the classifier on `data`; the returned model records the
/// options. `scale` is stored as the model's channel normalisation.
IntentModel fit_model(const FeatureData& data, const TrainOptions& opt, const ChannelScale& scale);
/// The whole chain from recordings.
IntentModel train_model(const std::vector<Recording>& recs, const TrainOptions& opt);
/// Blocked k-fold: each segment's windows are cut into k contiguous blocks and block j goes
/// to fold j, so every fold holds every class and overlapping neighbours stay together (a
/// shuffled split would put 75 %-overlapping windows on both sides). Returns the pooled
/// accuracy over all held-out windows.
double cross_validate(const FeatureData& data, const TrainOptions& opt, const ChannelScale& scale,
                      int k);

}  // namespace digitus::intent
