#pragma once
// digitus-emg-source: plays a multichannel EMG recording (UCI / CSV file, or the synthetic
// generator driven by a scripted gesture sequence) onto emg/frames at the recording's rate,
// in frames of `frame_samples` samples (docs/intent-nodes.md).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "digitus/bus/participant.hpp"
#include "digitus/intent/recording.hpp"
#include "digitus/node/executor.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::node {

/// Settings of the EMG source; defaults give a bare synthetic run.
struct EmgSourceConfig {
  std::string file;            ///< recording to play; empty = synthetic generator
  std::string format = "uci";  ///< "uci" | "csv"
  /// Synthetic gesture script: "label:seconds,label:seconds,..." (labels 1..classes, 1 = rest).
  std::string script = "1:1,2:1,1:1,3:1,1:1,4:1,1:1,5:1,1:1,6:1";
  int classes = 6;               ///< synthetic classes
  double electrode_shift = 0.0;  ///< synthetic electrode shift, channel spacings
  std::uint64_t seed = 1;        ///< synthetic generator seed
  int channels = 8;
  double rate_hz = 0.0;    ///< playback rate; 0 = the recording's (1000 / median dt)
  int frame_samples = 10;  ///< samples per EmgFrame (1..64, 8 x 64 values at most)
  bool loop = true;        ///< restart at the end of the recording
  /// Throws ConfigError naming the field.
  void validate() const;
};

/// The config file (YAML, keys = the field names above; "" = the defaults). Throws
/// FileError / ConfigError naming the file, line and field (unknown fields included).
EmgSourceConfig load_emg_source_config(const std::string& path);
/// The effective config as YAML (--print-config).
std::string to_yaml(const EmgSourceConfig& c);

/// Parses "label:seconds,..." into (label, samples) segments at rate_hz. Throws ConfigError
/// naming the entry when it is malformed, a label is outside 1..classes or a duration <= 0.
std::vector<std::pair<int, Eigen::Index>> parse_gesture_script(const std::string& script,
                                                               double rate_hz, int classes);

/// The recording the source plays (file or synthetic); throws FileError/DataError/ConfigError.
intent::Recording make_source_recording(const EmgSourceConfig& cfg);

/// Cuts a recording into EmgFrames and publishes them at the sample rate.
class EmgSource {
 public:
  /// Throws ConfigError when the recording is empty or its channels exceed the frame bound.
  EmgSource(bus::Participant& p, intent::Recording rec, const EmgSourceConfig& cfg,
            Dispatch dispatch = Dispatch::kThread);
  /// Fills the next frame (stamp, seq, data channel-major) without allocating; false at the
  /// end of a non-looping recording. `stamp_ns` is the time of the frame's last sample.
  [[nodiscard]] bool next_frame(bus::EmgFrame& f, std::uint64_t stamp_ns) noexcept;
  /// Publishes frames on absolute deadlines (frame period = frame_samples / rate) until stop,
  /// the duration (0 = unlimited) or the end of the recording; returns the exit code.
  int run(const StopFlag& stop, double duration_s);
  [[nodiscard]] double rate_hz() const noexcept { return rate_hz_; }
  /// Label of the sample played last (for logs).
  [[nodiscard]] int current_label() const noexcept { return label_; }
  [[nodiscard]] std::uint64_t frames_sent() const noexcept { return seq_; }
  [[nodiscard]] std::uint64_t write_errors() const noexcept { return write_errors_; }
  /// NodeStatus "emg_source": step time (frame fill + write), overruns as deadline misses,
  /// text "frame n, label l, <source>".
  [[nodiscard]] bus::NodeStatus make_status();

 private:
  intent::Recording rec_;
  bool step(const StepContext& ctx) noexcept;
  void fill_status(bus::NodeStatus& st) noexcept;

  bus::Writer<bus::EmgFrame> writer_;
  std::uint64_t overruns_ = 0;
  double rate_hz_;
  int frame_samples_;
  bool loop_;
  Eigen::Index row_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t write_errors_ = 0;
  int label_ = -1;
  int last_label_ = -2;
  double duration_s_ = 0.0;
  std::uint64_t start_ns_ = 0;
  bus::EmgFrame frame_{};
  std::unique_ptr<Executor> exec_;
};

}  // namespace digitus::node
