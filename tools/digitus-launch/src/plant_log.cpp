#include "digitus/launch/plant_log.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "digitus/bus/messages.hpp"
#include "digitus/common/csv.hpp"
#include "digitus/common/error.hpp"
#include "digitus/plot/plot.hpp"

namespace digitus::launch {

std::map<std::string, FingerTrace> read_plant_log(const std::string& path) {
  const csv::Table tab = csv::read_file(path, {}, "plant log");
  std::map<std::string, std::size_t> col;
  for (const char* w : {"t", "finger", "setpoint", "position", "duty", "current", "energy"})
    col[w] = tab.column(w, "a plant log has t,finger,setpoint,position,duty,current,energy");
  std::map<std::string, FingerTrace> out;
  for (const csv::Row& r : tab.rows) {
    tab.require_cells(r, tab.header.size(), true);
    // Set point, current and energy may be unknown (empty or nan); the others are numbers.
    auto num = [&](const char* name, bool allow_unknown) {
      const std::size_t i = col[name];
      const std::string& s = r.cells[i];
      if (allow_unknown && (s.empty() || s == "nan" || s == "NaN")) return std::nan("");
      return tab.number(r, i);
    };
    std::string finger = r.cells[col["finger"]];
    if (!finger.empty() && std::isdigit(static_cast<unsigned char>(finger[0]))) {
      const double id = tab.number(r, col["finger"]);
      if (id != std::floor(id) || id < 0 || id >= static_cast<double>(bus::kFingerCount))
        tab.fail(r, col["finger"], "finger id " + finger + " is not 0..5");
      finger = std::string(bus::finger_name(static_cast<std::uint8_t>(id)));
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
