// digitus-plot-run PLANT.csv --out DIR: set point, position and duty per finger as PNGs, from
// the plant's log (the demo's figures; digitus-launch --plot does the same after a run).
#include <iostream>

#include <CLI/CLI.hpp>

#include "digitus/launch/plant_log.hpp"
#include "digitus/common/exit_code.hpp"

int main(int argc, char** argv) {
  CLI::App app("digitus-plot-run: per-finger set point/position/duty PNGs from a plant log");
  std::string csv, out = "plots";
  app.add_option("plant_csv", csv, "plant log (t,finger,setpoint,position,duty,current,energy)")
      ->required();
  app.add_option("--out", out, "output folder (default: plots)");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-plot-run"); rc >= 0) return rc;
  try {
    for (const auto& f : digitus::launch::plot_plant_log(digitus::launch::read_plant_log(csv), out)) {
      std::cout << f << '\n';
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "digitus-plot-run: error: " << e.what() << '\n';
    return 2;
  }
}
