#include "digitus/node/intent_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"

namespace digitus::node {

void IntentNodeConfig::validate() const {
  if (strength < 0)
    throw ConfigError("intent node: strength must be >= 0 (got " + std::to_string(strength) + ")");
  if (source.size() > 31)
    throw ConfigError("intent node: source '" + source + "' longer than 31 characters");
  if (!(status_period_s > 0.0)) throw ConfigError("intent node: status_period_s must be > 0");
  if (!(emg_timeout_s > 0.0)) throw ConfigError("intent node: emg_timeout_s must be > 0");
  pipeline.validate();
}

IntentNodeConfig load_intent_node_config(const std::string& path) {
  IntentNodeConfig c;
  const YAML::Node n = load_yaml(path);
  const std::string where = path.empty() ? "intent node config" : path;
  yaml_check_node_keys(
      n,
      {"model", "grasp_map", "classifier", "strength", "source", "reject_below", "vote_window",
       "onset_on", "onset_off", "onset_hold", "status_period_s", "emg_timeout_s"},
      where);
  yaml_get(n, "model", c.model_path, where);
  yaml_get(n, "grasp_map", c.grasp_map_path, where);
  yaml_get(n, "classifier", c.classifier, where);
  yaml_get(n, "strength", c.strength, where);
  yaml_get(n, "source", c.source, where);
  yaml_get(n, "reject_below", c.pipeline.reject_below, where);
  yaml_get(n, "vote_window", c.pipeline.vote_window, where);
  yaml_get(n, "onset_on", c.pipeline.onset_on, where);
  yaml_get(n, "onset_off", c.pipeline.onset_off, where);
  yaml_get(n, "onset_hold", c.pipeline.onset_hold, where);
  yaml_get(n, "status_period_s", c.status_period_s, where);
  yaml_get(n, "emg_timeout_s", c.emg_timeout_s, where);
  return c;
}

std::string to_yaml(const IntentNodeConfig& c) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "model" << YAML::Value << c.model_path << YAML::Key
    << "grasp_map" << YAML::Value << c.grasp_map_path << YAML::Key << "classifier" << YAML::Value
    << c.classifier << YAML::Key << "strength" << YAML::Value << c.strength << YAML::Key << "source"
    << YAML::Value << c.source << YAML::Key << "reject_below" << YAML::Value
    << c.pipeline.reject_below << YAML::Key << "vote_window" << YAML::Value
    << c.pipeline.vote_window << YAML::Key << "onset_on" << YAML::Value << c.pipeline.onset_on
    << YAML::Key << "onset_off" << YAML::Value << c.pipeline.onset_off << YAML::Key << "onset_hold"
    << YAML::Value << c.pipeline.onset_hold << YAML::Key << "status_period_s" << YAML::Value
    << c.status_period_s << YAML::Key << "emg_timeout_s" << YAML::Value << c.emg_timeout_s
    << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

const char* to_string(FrameStatus s) noexcept {
  switch (s) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kBadFrame:
      return "bad frame";
    case FrameStatus::kBadSamples:
      return "bad samples";
    case FrameStatus::kWriteError:
      return "write error";
  }
  return "?";
}

bus::Qos grasp_writer_qos(int strength) {
  bus::Qos q = bus::topic_info(bus::TypeId::kGraspIntent).qos;
  q.ownership_strength = strength;
  return q;
}

namespace {
std::string default_source(const IntentNodeConfig& cfg, const intent::IntentModel& m) {
  if (!cfg.source.empty()) return cfg.source;
  return "intent-" + m.classifier->type() + "-s" + std::to_string(cfg.strength);
}
intent::IntentModel checked(intent::IntentModel m, const IntentNodeConfig& cfg) {
  cfg.validate();
  m.validate();
  if (!cfg.classifier.empty() && m.classifier->type() != cfg.classifier)
    throw ConfigError("intent node: --classifier " + cfg.classifier + " but the model holds a '" +
                      m.classifier->type() + "' classifier");
  if (m.window.channels > static_cast<int>(bus::kMaxEmgChannels))
    throw ModelError("intent node: the model expects " + std::to_string(m.window.channels) +
                     " channels; EmgFrame carries at most " + std::to_string(bus::kMaxEmgChannels));
  return m;
}
bus::WriterOptions grasp_options(int strength) {
  bus::WriterOptions o;
  o.qos = grasp_writer_qos(strength);
  return o;
}
}  // namespace

namespace {
ExecutorOptions executor_options(const std::string& source, const IntentNodeConfig& c, Dispatch d) {
  ExecutorOptions e;
  e.name = source.substr(0, 31);
  e.status_period_s = c.status_period_s;
  e.max_sleep_s = 0.1;
  e.dispatch = d;
  return e;
}
}  // namespace

IntentNode::IntentNode(bus::Participant& p, intent::IntentModel model, intent::GraspMap map,
                       IntentNodeConfig cfg, Dispatch dispatch)
    : cfg_(std::move(cfg)),
      source_(default_source(cfg_, model)),
      pipeline_(checked(std::move(model), cfg_), cfg_.pipeline, std::move(map)),
      channels_(pipeline_.model().window.channels),
      intent_writer_(p, grasp_options(cfg_.strength)),
      exec_(p, executor_options(source_, cfg_, dispatch)),
      frames_(p, exec_.input([] {
        bus::ReaderOptions<bus::EmgFrame> o;
        o.queue_depth = 16;  // frames are handled in order; a full queue drops and counts
        return o;
      }())) {
  if (source_.size() > 31) source_.resize(31);
  last_.grasp_id = 0xFFFF;
  exec_.set_ready([this] {
    if (!have_frame_) have_frame_ = frames_.take(frame_);
    return have_frame_;
  });
  exec_.set_step([this](const StepContext&) { return step(); });
  exec_.set_status([this](bus::NodeStatus& st) { fill_status(st); });
}

FrameStatus IntentNode::on_frame(const bus::EmgFrame& f) noexcept {
  ++n_.frames;
  if (last_frame_seq_ != 0 && f.seq != last_frame_seq_ + 1) ++n_.seq_gaps;
  last_frame_seq_ = f.seq;
  if (static_cast<int>(f.channels) != channels_ || f.samples == 0 || !(f.sample_rate_hz > 0.0F) ||
      f.data.size != static_cast<std::uint32_t>(f.channels) * f.samples) {
    ++n_.bad_frames;
    return FrameStatus::kBadFrame;
  }
  const double dt_ns = 1e9 / static_cast<double>(f.sample_rate_hz);
  FrameStatus result = FrameStatus::kOk;
  intent::Decision d;
  for (std::size_t s = 0; s < f.samples; ++s) {
    for (std::size_t c = 0; c < f.channels; ++c) sample_[c] = f.data[c * f.samples + s];
    ++n_.samples;
    const auto st = pipeline_.push(sample_.data(), f.channels, d);
    if (st == intent::PipelineStatus::kCollecting) continue;
    if (st == intent::PipelineStatus::kBadSample) {
      ++n_.bad_samples;
      if (result == FrameStatus::kOk) result = FrameStatus::kBadSamples;
      continue;
    }
    ++n_.windows;
    if (st == intent::PipelineStatus::kNoChange) ++n_.rejected;  // the held decision is resent
    if (d.grasp < 0) {
      ++n_.unmapped;
      continue;
    }
    bus::GraspIntent g;
    const auto later = static_cast<double>(f.samples - 1 - s);
    g.stamp_ns = f.stamp_ns - static_cast<std::uint64_t>(std::llround(later * dt_ns));
    g.seq = n_.intents + 1;
    g.grasp_id = static_cast<std::uint16_t>(d.grasp);
    (void)g.grasp_name.assign(intent::grasp_name(static_cast<intent::Grasp>(d.grasp)));
    g.confidence = static_cast<float>(d.confidence);
    g.strength = static_cast<float>(cfg_.strength);
    (void)g.source.assign(source_);
    if (intent_writer_.write(g) != bus::WriteStatus::kOk) {
      ++n_.write_errors;
      result = FrameStatus::kWriteError;
      continue;
    }
    ++n_.intents;
    last_ = g;
  }
  return result;
}

bool IntentNode::step() noexcept {
  if (!have_frame_) have_frame_ = frames_.take(frame_);
  if (!have_frame_) return false;
  while (have_frame_) {
    (void)on_frame(frame_);
    last_frame_ns_ = now_ns();
    have_frame_ = frames_.take(frame_);
  }
  return true;
}

void IntentNode::fill_status(bus::NodeStatus& st) {
  // At status rate: the log lines for a new decision and for matched readers too.
  if (last_.grasp_id != 0xFFFF && last_grasp_ != last_.grasp_name.view()) {
    last_grasp_ = std::string(last_.grasp_name.view());
    node::logf("digitus-intent: %s -> %s (confidence %.2f)\n", source_.c_str(), last_grasp_.c_str(),
               static_cast<double>(last_.confidence));
  }
  if (intent_writer_.status().matched() != matched_) {  // for logs and the failover test
    matched_ = intent_writer_.status().matched();
    node::logf("digitus-intent: %s: intent/grasp readers matched: %d\n", source_.c_str(),
               static_cast<int>(matched_));
  }
  const bool fresh = last_frame_ns_ != 0 &&
                     static_cast<double>(now_ns() - last_frame_ns_) * 1e-9 < cfg_.emg_timeout_s;
  const char* why = exec_.stopping()      ? "stopped"
                    : last_frame_ns_ == 0 ? "waiting for EMG"
                    : fresh               ? "classifying"
                                          : "no fresh EMG frames";
  st.mode = exec_.stopping()      ? bus::NodeStatus::kStopped
            : last_frame_ns_ == 0 ? bus::NodeStatus::kInit
            : fresh               ? bus::NodeStatus::kRunning
                                  : bus::NodeStatus::kDegraded;
  char text[128];
  std::snprintf(text, sizeof text, "%s; %llu windows, %llu intents (%s), %llu bad frames", why,
                static_cast<unsigned long long>(n_.windows),
                static_cast<unsigned long long>(n_.intents),
                last_.grasp_id == 0xFFFF ? "none" : last_.grasp_name.c_str(),
                static_cast<unsigned long long>(n_.bad_frames));
  (void)st.text.assign(text);
}

int IntentNode::run(const StopFlag& stop) {
  node::logf("digitus-intent: %s (%s, %d channels, window %d/%d) strength %d\n", source_.c_str(),
             pipeline_.model().classifier->type().c_str(), channels_,
             pipeline_.model().window.length, pipeline_.model().window.increment, cfg_.strength);
  (void)exec_.run(stop);
  node::logf(
      "digitus-intent: %s: %llu frames, %llu windows, %llu intents, %llu rejected, "
      "%llu bad frames, %llu frame seq gaps, %llu dropped\n",
      source_.c_str(), static_cast<unsigned long long>(n_.frames),
      static_cast<unsigned long long>(n_.windows), static_cast<unsigned long long>(n_.intents),
      static_cast<unsigned long long>(n_.rejected), static_cast<unsigned long long>(n_.bad_frames),
      static_cast<unsigned long long>(n_.seq_gaps),
      static_cast<unsigned long long>(frames_.dropped()));
  return 0;
}

}  // namespace digitus::node
