#pragma once
// digitus-intent: wraps intent::IntentPipeline. Every EMG window increment it classifies the
// window and publishes GraspIntent on intent/grasp with EXCLUSIVE ownership at its strength
// (liveliness lease from the topic table): the strongest live classifier drives the hand, a
// weaker one is a hot standby, a stronger one started later replaces the running one
// (docs/intent-nodes.md).
#include <array>
#include <cstdint>
#include <string>

#include "digitus/bus/participant.hpp"
#include "digitus/intent/grasp_map.hpp"
#include "digitus/intent/model_file.hpp"
#include "digitus/intent/pipeline.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::node {

/// Settings of one classifier node.
struct IntentNodeConfig {
  std::string model_path;      ///< intent model file (digitus-train --model); main() loads it
  std::string grasp_map_path;  ///< gesture -> grasp YAML ("" = the shipped/built-in map)
  std::string classifier;      ///< expected model classifier type ("" = accept any)
  int strength = 10;           ///< ownership strength on intent/grasp (>= 0)
  std::string source;          ///< GraspIntent.source and NodeStatus node ("" = intent-<clf>-s<S>)
  intent::PipelineConfig pipeline;
  double status_period_s = 1.0;  ///< NodeStatus rate
  double emg_timeout_s = 0.5;    ///< no frame for this long -> NodeStatus degraded
  /// Throws ConfigError naming the field.
  void validate() const;
};

/// The config file (YAML, keys model, grasp_map, classifier, strength, source, reject_below,
/// vote_window, onset_on, onset_off, onset_hold, status_period_s, emg_timeout_s; "" = the
/// defaults). Throws FileError / ConfigError naming the file, line and field.
IntentNodeConfig load_intent_node_config(const std::string& path);
/// The effective config as YAML (--print-config).
std::string to_yaml(const IntentNodeConfig& c);

/// What on_frame() did with one EmgFrame.
enum class FrameStatus : std::uint8_t {
  kOk,          ///< samples pushed (zero or more intents published)
  kBadFrame,    ///< wrong channel count, bad length or zero rate: dropped and counted
  kBadSamples,  ///< some samples non-finite: those dropped and counted
  kWriteError,  ///< a GraspIntent write failed
};
const char* to_string(FrameStatus s) noexcept;

/// Counters reported in NodeStatus text and logs.
struct IntentCounters {
  std::uint64_t frames = 0, samples = 0, windows = 0, intents = 0;
  std::uint64_t rejected = 0;  ///< windows below the confidence threshold (held decision sent)
  std::uint64_t unmapped = 0;  ///< decisions whose label has no grasp (nothing sent)
  std::uint64_t bad_frames = 0, bad_samples = 0, write_errors = 0, seq_gaps = 0;
};

class IntentNode {
 public:
  /// Checks the model against the config (classifier type) and the map; throws
  /// ConfigError/ModelError naming what does not fit. Creates the writer and the reader.
  IntentNode(bus::Participant& p, intent::IntentModel model, intent::GraspMap map,
             IntentNodeConfig cfg, Dispatch dispatch = Dispatch::kThread);
  /// Pushes every sample of a frame through the pipeline and publishes a GraspIntent per
  /// completed window. GraspIntent.stamp_ns is the time stamp of the window's last EMG
  /// sample (frame stamp minus the later samples' spacing), so any reader on the host gets
  /// the EMG-to-intent latency as now - stamp_ns. No allocation, never throws.
  [[nodiscard]] FrameStatus on_frame(const bus::EmgFrame& f) noexcept;
  /// Waits on emg/frames (Trigger, no polling), handles queued frames, publishes NodeStatus;
  /// returns the exit code when stop is set.
  int run(const StopFlag& stop);
  [[nodiscard]] const IntentCounters& counters() const noexcept { return n_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  /// Last published intent (grasp_id 0xFFFF before the first).
  [[nodiscard]] const bus::GraspIntent& last_intent() const noexcept { return last_; }

 private:
  void fill_status(bus::NodeStatus& st);
  bool step() noexcept;

  IntentNodeConfig cfg_;
  std::string source_;
  intent::IntentPipeline pipeline_;
  int channels_;
  bus::Writer<bus::GraspIntent> intent_writer_;
  Executor exec_;  // before the input
  bus::Reader<bus::EmgFrame> frames_;
  bus::EmgFrame frame_{};
  bool have_frame_ = false;
  std::string last_grasp_;
  std::int32_t matched_ = 0;
  std::array<float, bus::kMaxEmgChannels> sample_{};
  bus::GraspIntent last_;
  IntentCounters n_;
  std::uint64_t last_frame_seq_ = 0;
  std::uint64_t last_frame_ns_ = 0;
};

/// The QoS of intent/grasp from the topic table (EXCLUSIVE ownership, lease
/// bus::kGraspLeaseNs, deadline bus::kGraspDeadlineNs: one GraspIntent per window increment
/// keeps the offered deadline) with this writer's strength.
bus::Qos grasp_writer_qos(int strength);

}  // namespace digitus::node
