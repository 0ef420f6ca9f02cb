#include "digitus/launch/plant_log.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "digitus/bus/messages.hpp"
#include "digitus/common/error.hpp"
#include "digitus/plot/plot.hpp"

namespace digitus::launch {

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

std::map<std::string, FingerTrace> read_plant_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError("plant log '" + path + "' cannot be opened");
  std::string line;
  if (!std::getline(in, line)) throw DataError(path + ":1: empty file, wanted a CSV header");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split(line);
  const std::vector<std::string> want = {"t",    "finger",  "setpoint", "position",
                                         "duty", "current", "energy"};
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const auto& w : want) {
    if (!col.count(w)) {
      throw DataError(path + ":1: column '" + w + "' missing (header must have " +
                      "t,finger,setpoint,position,duty,current,energy)");
    }
  }
  std::map<std::string, FingerTrace> out;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line);
    if (f.size() < header.size()) {
      throw DataError(path + ":" + std::to_string(lineno) + ": " + std::to_string(f.size()) +
                      " fields, the header has " + std::to_string(header.size()));
    }
    auto num = [&](const std::string& name, bool allow_empty) {
      const std::string& s = f[col[name]];
      if (s.empty() || s == "nan" || s == "NaN") {
        if (allow_empty) return std::nan("");
        throw DataError(path + ":" + std::to_string(lineno) + ": column '" + name +
                        "' is empty (a number is required)");
      }
      // strtod, not stod: a subnormal value (a duty decaying towards 0) sets ERANGE but is a
      // perfectly good number; only text that is not a number, or overflows, is refused.
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end != s.c_str() + s.size() || std::isinf(v))
        throw DataError(path + ":" + std::to_string(lineno) + ": column '" + name + "' = '" + s +
                        "' is not a number");
      return v;
    };
    std::string finger = f[col["finger"]];
    if (!finger.empty() && std::isdigit(static_cast<unsigned char>(finger[0]))) {
      finger = std::string(bus::finger_name(static_cast<std::uint8_t>(std::stoi(finger))));
    }
    FingerTrace& tr = out[finger];
    tr.t.push_back(num("t", false));
    tr.setpoint.push_back(num("setpoint", true));
    tr.position.push_back(num("position", false));
    tr.duty.push_back(num("duty", false));
    tr.current.push_back(num("current", true));
    tr.energy.push_back(num("energy", true));
  }
  return out;
}

std::vector<std::string> plot_plant_log(const std::map<std::string, FingerTrace>& log,
                                        const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  std::vector<std::string> files;
  for (const auto& [name, tr] : log) {
    plot::Panel pos{name + ": set point and position", "t (s)", "angle (deg)", {}};
    plot::Series w{"set point", {}, {}, "lines"}, y{"position", tr.t, tr.position, "lines"};
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      if (!std::isnan(tr.setpoint[i])) {
        w.x.push_back(tr.t[i]);
        w.y.push_back(tr.setpoint[i]);
      }
    }
    if (!w.x.empty()) pos.series.push_back(w);
    pos.series.push_back(y);
    plot::Panel duty{name + ": duty", "t (s)", "duty (%)", {{"duty", tr.t, tr.duty, "steps"}}};
    const std::string png = out_dir + "/" + name + ".png";
    plot::render_png(png, {pos, duty});
    files.push_back(png);
  }
  return files;
}

}  // namespace digitus::launch
