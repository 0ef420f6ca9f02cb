#pragma once
// The plant's per-tick log (digitus-plant --log, docs/launch.md): a CSV with the header
//   t,finger,setpoint,position,duty,current,energy
// one row per finger and tick; `finger` is a name ("index") or an id (1); `setpoint` may be
// empty or "nan" when unknown; `energy` is the finger's cumulative electrical energy in J.
#include <map>
#include <string>
#include <vector>

namespace digitus::launch {

struct FingerTrace {
  std::vector<double> t, setpoint, position, duty, current, energy;
};

/// Per finger name. Throws FileError (unreadable) or DataError naming file:line and column.
std::map<std::string, FingerTrace> read_plant_log(const std::string& path);

/// One PNG per finger in out_dir (<finger>.png: set point and position; duty), via
/// digitus::plot (gnuplot). Returns the files written. Throws FileError.
std::vector<std::string> plot_plant_log(const std::map<std::string, FingerTrace>& log,
                                        const std::string& out_dir);

}  // namespace digitus::launch
