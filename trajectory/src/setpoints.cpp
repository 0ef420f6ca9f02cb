#include "digitus/trajectory/setpoints.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "digitus/common/csv.hpp"
#include "digitus/common/error.hpp"

namespace digitus::trajectory {
namespace {

bool parse_number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end != s.c_str() && *end == '\0' && std::isfinite(v);
}

}  // namespace

double Breakpoints::at(double t) const noexcept {
  if (points.empty()) return 0.0;
  if (t <= points.front().first) return points.front().second;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto& [t1, v1] = points[i];
    if (t <= t1) {
      const auto& [t0, v0] = points[i - 1];
      return t1 > t0 ? v0 + (v1 - v0) * (t - t0) / (t1 - t0) : v1;
    }
  }
  return points.back().second;
}

bool SetpointProfile::empty() const noexcept {
  for (const auto& f : fingers)
    if (f) return false;
  return true;
}

SetpointProfile parse_setpoints(const std::string& text, const std::string& where) {
  SetpointProfile p;
  std::vector<std::size_t> columns;  // finger id per value column
  csv::Options opt;
  opt.comments = true;
  csv::Table tab;
  try {
    tab = csv::parse(text, where, opt);
  } catch (const DataError& e) {
    throw ConfigError(e.what());  // set points are configuration: one error type for them
  }
  const auto& header = tab.header;
  const std::string hloc = tab.at(tab.header_row.line, 0);
  if (header.size() < 2 || header[0] != "time_s")
    throw ConfigError(hloc + "the header must be \"time_s,<finger>[,<finger>...]\"");
  for (std::size_t c = 1; c < header.size(); ++c) {
    const auto id = finger_index(header[c]);
    if (!id)
      throw ConfigError(tab.at(tab.header_row.line, tab.header_row.columns[c]) + "column " +
                        std::to_string(c + 1) + ": unknown finger '" + csv::visible(header[c]) +
                        "'; allowed: " + finger_name_list());
    if (p.fingers[*id])
      throw ConfigError(hloc + "finger '" + header[c] + "' named twice in the header");
    p.fingers[*id] = Breakpoints{};
    columns.push_back(*id);
  }
  double last_t = -1.0;
  for (const csv::Row& r : tab.rows) {
    const std::string loc = tab.at(r.line, 0);
    if (r.cells.size() != columns.size() + 1)
      throw ConfigError(loc + std::to_string(r.cells.size()) + " values; the header names " +
                        std::to_string(columns.size() + 1) + " columns");
    auto col = [&](std::size_t c) { return tab.at(r.line, r.columns[c]); };
    double t = 0.0;
    if (!parse_number(r.cells[0], t) || t < 0.0)
      throw ConfigError(col(0) + "column 1 (time_s): '" + csv::visible(r.cells[0]) +
                        "' is not a finite time >= 0 s");
    if (!(t > last_t))
      throw ConfigError(col(0) + "time " + r.cells[0] +
                        " s is not after the previous row's; times must strictly increase");
    last_t = t;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      double v = 0.0;
      if (!parse_number(r.cells[c + 1], v))
        throw ConfigError(col(c + 1) + "column " + std::to_string(c + 2) + " (" +
                          std::string(kFingerNames[columns[c]]) + "): '" +
                          csv::visible(r.cells[c + 1]) + "' is not a finite angle in deg");
      p.fingers[columns[c]]->points.emplace_back(t, v);
    }
  }
  if (columns.empty()) throw ConfigError(where + ": no header \"time_s,<finger>...\"");
  if (p.fingers[columns[0]]->points.empty()) throw ConfigError(where + ": no breakpoint rows");
  return p;
}

SetpointProfile load_setpoints(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw FileError("cannot read set-point file " + path);
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_setpoints(ss.str(), path);
}

std::string to_setpoints_csv(const Breakpoints& reference,
                             const std::vector<std::size_t>& fingers) {
  std::string out = "time_s";
  for (auto f : fingers) out += "," + std::string(kFingerNames.at(f));
  out += "\n";
  char buf[64];
  for (const auto& [t, v] : reference.points) {
    std::snprintf(buf, sizeof buf, "%.17g", t);
    out += buf;
    std::snprintf(buf, sizeof buf, ",%.17g", v);
    for (std::size_t i = 0; i < fingers.size(); ++i) out += buf;
    out += "\n";
  }
  return out;
}

}  // namespace digitus::trajectory
