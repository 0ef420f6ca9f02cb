#include "digitus/intent/recording.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "digitus/common/csv.hpp"
#include "digitus/common/error.hpp"

namespace digitus::intent {
namespace {

// Shared reader: header check, `time, ch1..chN, class` per row (csv::parse: RFC 4180, CRLF,
// a UTF-8 BOM; the UCI files are tab-separated).
Recording read_table(const std::string& path, char sep, int channels, bool uci) {
  if (channels < 1) throw ConfigError("channels must be >= 1");
  csv::Options opt;
  opt.separator = sep;
  const csv::Table tab = csv::read_file(path, opt, "EMG recording");
  const auto& header = tab.header;
  const std::size_t fields = static_cast<std::size_t>(channels) + 2;
  if (header.size() != fields) {
    throw DataError(tab.at(tab.header_row.line, 0) + "header has " +
                    std::to_string(header.size()) + " columns, expected " +
                    std::to_string(fields) + " (time, " + std::to_string(channels) +
                    " channels, class)" +
                    (uci ? "; the UCI format is `time channel1..channel8 class`" : ""));
  }
  if (uci && (header.front() != "time" || header.back() != "class")) {
    throw DataError(tab.at(tab.header_row.line, 0) +
                    "header must start with \"time\" and end with \"class\"");
  }
  std::vector<double> t, data;
  std::vector<int> labels;
  for (const csv::Row& r : tab.rows) {
    if (r.cells.size() != fields) {
      throw DataError(tab.at(r.line, 0) + std::to_string(r.cells.size()) + " fields, expected " +
                      std::to_string(fields) + " (truncated line or wrong channel count)");
    }
    t.push_back(tab.number(r, 0));
    for (std::size_t c = 1; c + 1 < fields; ++c) data.push_back(tab.number(r, c));
    const double lab = tab.number(r, fields - 1);
    if (lab != std::floor(lab) || lab < 0 || (uci && lab > 7) || lab > 1e6) {
      tab.fail(r, fields - 1,
               "class label " + r.cells.back() + " is not allowed (" +
                   (uci ? "UCI labels are integers 0..7" : "labels are integers >= 0") + ")");
    }
    labels.push_back(static_cast<int>(lab));
  }
  if (t.empty()) throw DataError(path + ": no data rows");
  Recording r;
  r.source = path;
  const auto n = static_cast<Eigen::Index>(t.size());
  r.time_ms = Eigen::Map<Eigen::VectorXd>(t.data(), n);
  r.samples = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      data.data(), n, channels);
  r.labels = Eigen::Map<Eigen::VectorXi>(labels.data(), n);
  return r;
}

}  // namespace

TimingStats timing_stats(const Recording& r) {
  TimingStats s;
  if (r.time_ms.size() < 2) return s;
  std::vector<double> dt(static_cast<std::size_t>(r.time_ms.size() - 1));
  for (Eigen::Index i = 1; i < r.time_ms.size(); ++i) {
    dt[static_cast<std::size_t>(i - 1)] = r.time_ms[i] - r.time_ms[i - 1];
  }
  auto sorted = dt;
  std::sort(sorted.begin(), sorted.end());
  s.median_dt_ms = sorted[sorted.size() / 2];
  s.min_dt_ms = sorted.front();
  s.max_dt_ms = sorted.back();
  for (double d : dt) s.irregular_rows += d != s.median_dt_ms;
  return s;
}

Recording read_uci_emg(const std::string& path, int channels) {
  return read_table(path, '\t', channels, true);
}

Recording read_emg_csv(const std::string& path, int channels) {
  return read_table(path, ',', channels, false);
}

Recording read_recording(const std::string& path, const std::string& format, int channels) {
  if (format == "uci") return read_uci_emg(path, channels);
  if (format == "csv") return read_emg_csv(path, channels);
  throw ConfigError("unknown recording format \"" + format + "\"; allowed: uci, csv");
}

void write_emg_csv(const Recording& r, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw FileError("cannot write \"" + path + "\"");
  out << "time_ms";
  for (int c = 0; c < r.channels(); ++c) out << ",ch" << (c + 1);
  out << ",class\n";
  out.precision(17);
  for (Eigen::Index i = 0; i < r.rows(); ++i) {
    out << (r.time_ms.size() == r.rows() ? r.time_ms[i] : static_cast<double>(i));
    for (int c = 0; c < r.channels(); ++c) out << ',' << r.samples(i, c);
    out << ',' << r.labels[i] << '\n';
  }
  if (!out) throw FileError("error while writing \"" + path + "\"");
}

std::vector<int> distinct_labels(const Recording& r, int drop) {
  std::set<int> s;
  for (Eigen::Index i = 0; i < r.labels.size(); ++i) {
    if (r.labels[i] != drop) s.insert(r.labels[i]);
  }
  return {s.begin(), s.end()};
}

}  // namespace digitus::intent
