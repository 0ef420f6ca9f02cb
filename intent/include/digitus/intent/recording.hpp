#pragma once
// Labelled multichannel EMG recordings read from files: the UCI "EMG data for gestures" text
// format (tab separated `time channel1..8 class`, time in ms) and a plain CSV
// (`time_ms,ch1,..,chN,class` with a header row).
#include <string>
#include <vector>

#include <Eigen/Core>

namespace digitus::intent {

/// One recording: rows are samples.
struct Recording {
  std::string source;       ///< file path or "synthetic"
  Eigen::VectorXd time_ms;  ///< per-row time stamp
  Eigen::MatrixXd samples;  ///< rows x channels
  Eigen::VectorXi labels;   ///< per-row class label (0 = unlabelled in UCI files)
  [[nodiscard]] int channels() const noexcept { return static_cast<int>(samples.cols()); }
  [[nodiscard]] Eigen::Index rows() const noexcept { return samples.rows(); }
};

/// Spacing of the time stamps (the UCI files are nominally 1 kHz but irregular).
struct TimingStats {
  double median_dt_ms = 0, min_dt_ms = 0, max_dt_ms = 0;
  Eigen::Index irregular_rows = 0;  ///< rows whose spacing differs from the median
};
TimingStats timing_stats(const Recording& r);

/// Reads a UCI EMG gestures file. Throws FileError (cannot open) or DataError naming the
/// file, line and field: wrong header or field count (truncated line), non-numeric or
/// non-finite value, a label outside 0..7, no rows.
Recording read_uci_emg(const std::string& path, int channels = 8);
/// Reads a CSV `time_ms,ch1..chN,class` (header row required); same checks, any label >= 0.
Recording read_emg_csv(const std::string& path, int channels = 8);
/// format: "uci" or "csv"; throws ConfigError for another format.
Recording read_recording(const std::string& path, const std::string& format, int channels = 8);
/// Writes the CSV format (for the synthetic generator and tests).
void write_emg_csv(const Recording& r, const std::string& path);

/// Sorted distinct labels present, excluding `drop`.
std::vector<int> distinct_labels(const Recording& r, int drop = 0);

}  // namespace digitus::intent
