#include "digitus/node/emg_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"
#include "digitus/intent/synthetic.hpp"

namespace digitus::node {

void EmgSourceConfig::validate() const {
  if (!file.empty() && format != "uci" && format != "csv")
    throw ConfigError("emg source: format '" + format + "' unknown (allowed: uci, csv)");
  if (channels < 1 || channels > static_cast<int>(bus::kMaxEmgChannels))
    throw ConfigError("emg source: channels " + std::to_string(channels) + " out of range " +
                      "(allowed: 1.." + std::to_string(bus::kMaxEmgChannels) + ")");
  if (frame_samples < 1 || frame_samples > static_cast<int>(bus::kMaxEmgSamples))
    throw ConfigError("emg source: frame_samples " + std::to_string(frame_samples) +
                      " out of range (allowed: 1.." + std::to_string(bus::kMaxEmgSamples) + ")");
  if (!(rate_hz >= 0.0) || !std::isfinite(rate_hz))
    throw ConfigError("emg source: rate_hz must be >= 0 (0 = the recording's rate)");
  if (classes < 2) throw ConfigError("emg source: classes must be >= 2");
  if (!std::isfinite(electrode_shift))
    throw ConfigError("emg source: electrode_shift must be a finite number of channel spacings");
}

EmgSourceConfig load_emg_source_config(const std::string& path) {
  EmgSourceConfig c;
  const YAML::Node n = load_yaml(path);
  const std::string where = path.empty() ? "emg source config" : path;
  yaml_check_node_keys(n,
                       {"file", "format", "script", "classes", "electrode_shift", "seed",
                        "channels", "rate_hz", "frame_samples", "loop"},
                       where);
  yaml_get(n, "file", c.file, where);
  yaml_get(n, "format", c.format, where);
  yaml_get(n, "script", c.script, where);
  yaml_get(n, "classes", c.classes, where);
  yaml_get(n, "electrode_shift", c.electrode_shift, where);
  yaml_get(n, "seed", c.seed, where);
  yaml_get(n, "channels", c.channels, where);
  yaml_get(n, "rate_hz", c.rate_hz, where);
  yaml_get(n, "frame_samples", c.frame_samples, where);
  yaml_get(n, "loop", c.loop, where);
  return c;
}

std::string to_yaml(const EmgSourceConfig& c) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "file" << YAML::Value << c.file << YAML::Key << "format"
    << YAML::Value << c.format << YAML::Key << "script" << YAML::Value << c.script << YAML::Key
    << "classes" << YAML::Value << c.classes << YAML::Key << "electrode_shift" << YAML::Value
    << c.electrode_shift << YAML::Key << "seed" << YAML::Value << c.seed << YAML::Key << "channels"
    << YAML::Value << c.channels << YAML::Key << "rate_hz" << YAML::Value << c.rate_hz << YAML::Key
    << "frame_samples" << YAML::Value << c.frame_samples << YAML::Key << "loop" << YAML::Value
    << c.loop << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::vector<std::pair<int, Eigen::Index>> parse_gesture_script(const std::string& script,
                                                               double rate_hz, int classes) {
  std::vector<std::pair<int, Eigen::Index>> out;
  std::stringstream ss(script);
  std::string item;
  int index = 0;
  while (std::getline(ss, item, ',')) {
    ++index;
    const auto where = "gesture script entry " + std::to_string(index) + " '" + item + "'";
    const auto colon = item.find(':');
    if (colon == std::string::npos)
      throw ConfigError(where + ": expected label:seconds (e.g. 2:1.5)");
    int label = 0;
    double seconds = 0.0;
    try {
      std::size_t used = 0;
      label = std::stoi(item.substr(0, colon), &used);
      if (used != colon) throw std::invalid_argument("label");
      const std::string sec = item.substr(colon + 1);
      seconds = std::stod(sec, &used);
      if (used != sec.size()) throw std::invalid_argument("seconds");
    } catch (const std::logic_error&) {
      throw ConfigError(where + ": expected label:seconds with an integer label and a number");
    }
    if (label < 1 || label > classes)
      throw ConfigError(where + ": label outside 1.." + std::to_string(classes));
    if (!(seconds > 0.0) || !std::isfinite(seconds))
      throw ConfigError(where + ": duration must be > 0 s");
    out.emplace_back(label, static_cast<Eigen::Index>(std::llround(seconds * rate_hz)));
  }
  if (out.empty()) throw ConfigError("gesture script is empty (expected label:seconds,...)");
  return out;
}

intent::Recording make_source_recording(const EmgSourceConfig& cfg) {
  cfg.validate();
  if (!cfg.file.empty()) return intent::read_recording(cfg.file, cfg.format, cfg.channels);
  intent::SyntheticEmgConfig s;
  s.channels = cfg.channels;
  s.classes = cfg.classes;
  s.electrode_shift = cfg.electrode_shift;
  s.seed = cfg.seed;
  s.sample_rate_hz = cfg.rate_hz > 0.0 ? cfg.rate_hz : 1000.0;
  intent::SyntheticEmg gen(s);
  return gen.recording(parse_gesture_script(cfg.script, s.sample_rate_hz, cfg.classes));
}

namespace {
double recording_rate(const intent::Recording& rec, double configured) {
  if (configured > 0.0) return configured;
  const auto t = intent::timing_stats(rec);
  if (!(t.median_dt_ms > 0.0)) return 1000.0;  // one row, or no time stamps: nominal 1 kHz
  return 1000.0 / t.median_dt_ms;
}
}  // namespace

EmgSource::EmgSource(bus::Participant& p, intent::Recording rec, const EmgSourceConfig& cfg,
                     Dispatch dispatch)
    : rec_(std::move(rec)),
      writer_(p),
      rate_hz_(recording_rate(rec_, cfg.rate_hz)),
      frame_samples_(cfg.frame_samples),
      loop_(cfg.loop) {
  cfg.validate();
  if (rec_.rows() == 0)
    throw ConfigError("emg source: the recording '" + rec_.source + "' is empty");
  if (rec_.channels() > static_cast<int>(bus::kMaxEmgChannels))
    throw ConfigError("emg source: " + std::to_string(rec_.channels()) +
                      " channels exceed the EmgFrame bound " +
                      std::to_string(bus::kMaxEmgChannels));
  ExecutorOptions eo;
  eo.name = "emg_source";
  eo.status_period_s = 0.5;
  eo.period_s = frame_samples_ / rate_hz_;  // absolute deadlines: no drift from the write time
  eo.overrun = TimerOverrun::kResync;  // preempted: resume from now, do not burst
  eo.dispatch = dispatch;
  exec_ = std::make_unique<Executor>(p, eo);
  exec_->set_step([this](const StepContext& c) { return step(c); });
  exec_->set_status([this](bus::NodeStatus& st) { fill_status(st); });
  exec_->set_deadline_misses(&overruns_);
}

bool EmgSource::next_frame(bus::EmgFrame& f, std::uint64_t stamp_ns) noexcept {
  if (row_ >= rec_.rows()) {
    if (!loop_) return false;
    row_ = 0;
  }
  const int ch = rec_.channels();
  // The frame holds frame_samples rows, or what is left of a non-looping recording.
  int n = 0;
  for (; n < frame_samples_; ++n) {
    if (row_ >= rec_.rows()) {
      if (!loop_) break;
      row_ = 0;
    }
    for (int c = 0; c < ch; ++c) {
      f.data[static_cast<std::size_t>(c * frame_samples_ + n)] =
          static_cast<float>(rec_.samples(row_, c));
    }
    label_ = rec_.labels(row_);
    ++row_;
  }
  if (n < frame_samples_) {  // compact channel-major layout for a short last frame
    for (int c = 1; c < ch; ++c) {
      for (int s = 0; s < n; ++s) {
        f.data[static_cast<std::size_t>(c * n + s)] =
            f.data[static_cast<std::size_t>(c * frame_samples_ + s)];
      }
    }
  }
  f.stamp_ns = stamp_ns;
  f.seq = ++seq_;
  f.channels = static_cast<std::uint16_t>(ch);
  f.samples = static_cast<std::uint16_t>(n);
  f.sample_rate_hz = static_cast<float>(rate_hz_);
  f.data.size = static_cast<std::uint32_t>(ch * n);
  return n > 0;
}

void EmgSource::fill_status(bus::NodeStatus& st) noexcept {
  st.mode = seq_ == 0
                ? bus::NodeStatus::kInit
                : (write_errors_ > 0 ? bus::NodeStatus::kDegraded : bus::NodeStatus::kRunning);
  char text[128];
  std::snprintf(text, sizeof text, "frame %llu, label %d, %s",
                static_cast<unsigned long long>(seq_), label_, rec_.source.c_str());
  (void)st.text.assign(std::string_view(text, std::min<std::size_t>(std::strlen(text), 127)));
}

bus::NodeStatus EmgSource::make_status() { return exec_->make_status(); }

bool EmgSource::step(const StepContext& ctx) noexcept {
  if (ctx.wake != Wake::kTimer) return false;
  if (ctx.timer_tick == 0) return true;  // the first frame is due one period after the start
  if (duration_s_ > 0.0 && static_cast<double>(ctx.now_ns - start_ns_) * 1e-9 >= duration_s_) {
    exec_->request_stop();
    return false;
  }
  if (!next_frame(frame_, ctx.now_ns)) {
    exec_->request_stop();
    return false;
  }
  if (writer_.write(frame_) != bus::WriteStatus::kOk) ++write_errors_;
  if (ctx.timer_lateness_ns > static_cast<std::int64_t>(exec_->options().period_s * 1e9))
    ++overruns_;  // later than a whole frame period
  if (label_ != last_label_) {
    node::logf("digitus-emg-source: frame %llu: gesture label %d\n",
               static_cast<unsigned long long>(seq_), label_);
    last_label_ = label_;
  }
  return true;
}

int EmgSource::run(const StopFlag& stop, double duration_s) {
  node::logf(
      "digitus-emg-source: %s, %ld samples x %d channels at %.1f Hz, frames of %d "
      "(%.1f frames/s)%s\n",
      rec_.source.c_str(), static_cast<long>(rec_.rows()), rec_.channels(), rate_hz_,
      frame_samples_, rate_hz_ / frame_samples_, loop_ ? ", looping" : "");
  duration_s_ = duration_s;
  start_ns_ = now_ns();
  (void)exec_->run(stop);
  node::logf("digitus-emg-source: sent %llu frames, %llu write errors\n",
             static_cast<unsigned long long>(seq_), static_cast<unsigned long long>(write_errors_));
  return 0;
}

}  // namespace digitus::node
