#pragma once
// The intent model file: JSON, format "digitus.intent" version 1 (docs/intent.md). It records
// everything the per-window path needs: window geometry and channel count, the feature set and
// its thresholds, the per-channel scale and the feature standardisation, the class labels and
// the classifier's parameters and learned state.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "digitus/intent/classifier.hpp"
#include "digitus/intent/features.hpp"
#include "digitus/intent/window.hpp"

namespace digitus::intent {

/// A trained model: preprocessing plus classifier. Move-only (it owns the classifier).
struct IntentModel {
  WindowConfig window;
  std::string feature_set = "htd";  ///< the spec parse_feature_set() accepted
  FeatureParams feature_params;
  ChannelScale channel_scale;    ///< empty = no per-channel normalisation
  Eigen::VectorXd feature_mean;  ///< z-score of the features: (f - mean) / std
  Eigen::VectorXd feature_std;
  std::vector<int> classes;  ///< class index -> user label
  std::unique_ptr<Classifier> classifier;
  nlohmann::json provenance = nlohmann::json::object();

  /// Throws ModelError naming the field when the parts do not fit together.
  void validate() const;
  /// Throws ModelError when the model was trained for another feature set, channel count or
  /// window (what it expected and what it got).
  void check_compatible(const std::string& feature_set, int channels,
                        const WindowConfig* window = nullptr) const;
  /// The feature extractor this model was trained with.
  [[nodiscard]] FeatureExtractor make_extractor() const;
  /// Standardises raw features in place (rows = samples); no allocation.
  void standardise(Eigen::Ref<Eigen::MatrixXd> raw_rows) const noexcept;
  /// Class labels for rows of raw (unstandardised) features; offline helper.
  [[nodiscard]] Eigen::VectorXi predict_labels(const Eigen::MatrixXd& raw) const;
};

nlohmann::json to_json(const IntentModel& m);
/// Parses and validates; `where` names the source in error messages.
IntentModel intent_model_from_json(const nlohmann::json& j, const std::string& where = "model");
/// Throws FileError or ModelError with the path.
IntentModel load_intent_model(const std::string& path);
void save_intent_model(const IntentModel& m, const std::string& path);

}  // namespace digitus::intent
