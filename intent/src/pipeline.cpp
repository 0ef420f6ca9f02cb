#include "digitus/intent/pipeline.hpp"

#include <cmath>
#include <string>

#include "digitus/common/error.hpp"

namespace digitus::intent {

void PipelineConfig::validate() const {
  if (!(reject_below >= 0.0 && reject_below <= 1.0)) {
    throw ConfigError("pipeline.reject_below must be in [0, 1], got " +
                      std::to_string(reject_below));
  }
  if (vote_window < 1) {
    throw ConfigError("pipeline.vote_window must be >= 1, got " + std::to_string(vote_window));
  }
  if (onset_on > 0.0 && !(onset_off >= 0.0 && onset_off <= onset_on)) {
    throw ConfigError("pipeline.onset_off must be in [0, onset_on]");
  }
  if (onset_hold < 1) throw ConfigError("pipeline.onset_hold must be >= 1");
}

const char* to_string(PipelineStatus s) noexcept {
  switch (s) {
    case PipelineStatus::kCollecting:
      return "collecting";
    case PipelineStatus::kDecision:
      return "decision";
    case PipelineStatus::kNoChange:
      return "no_change";
    case PipelineStatus::kBadSample:
      return "bad_sample";
  }
  return "unknown";
}

namespace {
IntentModel validated(IntentModel m) {
  m.validate();
  return m;
}
}  // namespace

IntentPipeline::IntentPipeline(IntentModel model, PipelineConfig cfg,
                               std::optional<GraspMap> grasps)
    : model_(validated(std::move(model))),
      cfg_(cfg),
      grasps_(std::move(grasps)),
      fx_(model_.make_extractor()),
      window_(model_.window),
      scaled_(model_.window.length, model_.window.channels),
      features_(fx_.size()),
      scores_(static_cast<Eigen::Index>(model_.classes.size())),
      rejector_{cfg.reject_below},
      vote_(cfg.vote_window, static_cast<int>(model_.classes.size())),
      onset_(cfg.onset_on, cfg.onset_off > 0 ? cfg.onset_off : cfg.onset_on, cfg.onset_hold) {
  cfg_.validate();
  // The rest class: the map's rest label, else label 1 (UCI "rest") if present.
  int rest_label = 1;
  if (grasps_ && grasps_->rest_label()) rest_label = *grasps_->rest_label();
  for (std::size_t i = 0; i < model_.classes.size(); ++i) {
    if (model_.classes[i] == rest_label) rest_index_ = static_cast<int>(i);
  }
  if (cfg_.onset_on > 0.0 && rest_index_ < 0) {
    throw ConfigError("pipeline: onset detection needs a rest class (label " +
                      std::to_string(rest_label) + ") in the model");
  }
}

void IntentPipeline::reset() noexcept {
  window_.reset();
  vote_.reset();
  onset_.reset();
  have_last_ = false;
  last_ = Decision{};
}

int IntentPipeline::classify_scaled(const Window& w) noexcept {
  fx_.extract(w, features_);
  features_ = (features_ - model_.feature_mean).cwiseQuotient(model_.feature_std);
  return model_.classifier->predict(features_, scores_);
}

int IntentPipeline::classify_window(const Window& raw) noexcept {
  if (model_.channel_scale.scale.size() == raw.cols()) {
    scaled_.noalias() = raw * model_.channel_scale.scale.asDiagonal();
  } else {
    scaled_ = raw;
  }
  return classify_scaled(scaled_);
}

template <class T>
PipelineStatus IntentPipeline::push_impl(const T* sample, std::size_t n, Decision& out) noexcept {
  if (sample == nullptr || n != static_cast<std::size_t>(model_.window.channels)) {
    return PipelineStatus::kBadSample;
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (!std::isfinite(static_cast<double>(sample[c]))) return PipelineStatus::kBadSample;
  }
  if (!window_.push(sample, model_.channel_scale.scale)) return PipelineStatus::kCollecting;
  return decide(out);
}

PipelineStatus IntentPipeline::decide(Decision& out) noexcept {
  const Window& w = window_.window();
  Decision d;
  d.sample = window_.samples_seen() - 1;
  bool accepted = true;
  if (cfg_.onset_on > 0.0) {
    // Activity: mean MAV over channels of the normalised window (Hudgins' MAV).
    const double activity = w.cwiseAbs().mean();
    if (!onset_.update(activity)) {
      d.class_index = rest_index_;
      d.confidence = 1.0;
      d.at_rest = true;
    }
  }
  if (!d.at_rest) {
    const int cls = classify_scaled(w);
    d.class_index = cls;
    d.confidence = scores_[cls];
    accepted = rejector_.accept(d.confidence);
  }
  if (!accepted) {
    // Confidence rejection: "no change", the previous decision stands.
    out = last_;
    out.sample = d.sample;
    return have_last_ ? PipelineStatus::kNoChange : PipelineStatus::kCollecting;
  }
  // Onset rest has its own smoothing (hysteresis); only classified windows are voted on.
  if (!d.at_rest) {
    const int voted = vote_.push(d.class_index);
    if (voted != d.class_index) {
      d.class_index = voted;
      d.confidence = scores_[voted];  // this window's score of the voted class
    }
  }
  d.label = model_.classes[static_cast<std::size_t>(d.class_index)];
  d.grasp = -1;
  if (grasps_) {
    if (const auto g = grasps_->grasp_for(d.label)) d.grasp = static_cast<int>(*g);
  }
  last_ = d;
  have_last_ = true;
  out = d;
  return PipelineStatus::kDecision;
}

PipelineStatus IntentPipeline::push(const float* sample, std::size_t n, Decision& out) noexcept {
  return push_impl(sample, n, out);
}
PipelineStatus IntentPipeline::push(const double* sample, std::size_t n, Decision& out) noexcept {
  return push_impl(sample, n, out);
}

}  // namespace digitus::intent
