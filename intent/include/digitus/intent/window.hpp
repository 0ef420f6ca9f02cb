#pragma once
// Windowing of multichannel EMG: a window of `length` samples every `increment` samples
// (LibEMG's window_size / window_increment; e.g. 200 ms / 50 ms at 1 kHz).
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace digitus::intent {

/// A window of EMG: rows are samples (oldest first), columns are channels; column-major, so
/// each channel is contiguous.
using Window = Eigen::MatrixXd;

/// Window geometry, in samples.
struct WindowConfig {
  int length = 200;                ///< samples per window (200 ms at 1 kHz)
  int increment = 50;              ///< samples between window starts (50 ms at 1 kHz)
  int channels = 8;                ///< EMG channels (the Myo armband has 8)
  double sample_rate_hz = 1000.0;  ///< nominal rate; windows are counted in samples

  /// Throws ConfigError naming the field (length >= 2, 1 <= increment, channels >= 1, rate > 0).
  void validate() const;
};

/// Per-channel normalisation: x_c <- x_c * scale_c. fit() sets scale_c = 1 / RMS_c of the
/// training samples, so feature thresholds are in units of each channel's RMS.
struct ChannelScale {
  Eigen::VectorXd scale;  ///< one factor per channel (empty = identity)
  /// Fits 1/RMS per channel over the rows of `samples` (rows = samples). A channel with
  /// zero RMS keeps scale 1.
  static ChannelScale fit(const Eigen::Ref<const Eigen::MatrixXd>& samples);
};

/// Streaming window assembler: push one multichannel sample at a time; every `increment`
/// samples once `length` have arrived, a window is ready. Buffers are sized at construction;
/// push() never allocates or throws.
class SlidingWindow {
 public:
  explicit SlidingWindow(const WindowConfig& cfg = {});
  /// Appends one sample (cfg.channels values, scaled by `scale` when it is non-empty).
  /// Returns true when a new window is complete; read it with window().
  [[nodiscard]] bool push(const double* sample, const Eigen::VectorXd& scale) noexcept;
  [[nodiscard]] bool push(const float* sample, const Eigen::VectorXd& scale) noexcept;
  /// The last completed window, oldest sample first (valid after push() returned true).
  [[nodiscard]] const Window& window() const noexcept { return window_; }
  /// Number of samples pushed since construction or reset().
  [[nodiscard]] std::size_t samples_seen() const noexcept { return seen_; }
  void reset() noexcept;
  [[nodiscard]] const WindowConfig& config() const noexcept { return cfg_; }

 private:
  template <class T>
  bool push_impl(const T* sample, const Eigen::VectorXd& scale) noexcept;
  WindowConfig cfg_;
  Eigen::MatrixXd ring_;  // length x channels
  Window window_;         // length x channels, chronological
  int head_ = 0;          // next row of ring_ to write
  std::size_t seen_ = 0;
  int since_last_ = 0;
};

/// A contiguous run of samples with one label.
struct Segment {
  Eigen::Index begin = 0;  ///< first row
  Eigen::Index end = 0;    ///< one past the last row
  int label = 0;
};

/// Contiguous runs of equal labels in `labels`.
std::vector<Segment> label_segments(const Eigen::VectorXi& labels);

/// Start rows of the full windows that lie inside one segment (a window never straddles a
/// label change): begin, begin + increment, ... while start + length <= end.
std::vector<Eigen::Index> window_starts(const Segment& s, const WindowConfig& cfg);

}  // namespace digitus::intent
