#pragma once
// Line plots rendered to PNG by gnuplot.
#include <string>
#include <utility>
#include <vector>

namespace digitus::plot {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string style = "lines";  ///< gnuplot style: lines, steps, points, impulses, boxes
  std::string color = "";       ///< "#rrggbb"; empty: gnuplot's next colour
  bool dash = false;            ///< dashed line
};

struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  double xmin = 0, xmax = 0;  ///< both 0: autoscale
  bool logy = false;          ///< logarithmic y axis
  bool boxes = false;         ///< bar chart: solid boxes of box_width, x tics from xtics
  double box_width = 0.2;
  std::vector<std::pair<double, std::string>> xtics = {};  ///< labelled x tics (empty: numeric)
};

/// Writes `png_path` with the panels stacked vertically. The data and script go next to it
/// (`<png>.dat`, `<png>.gp`) so a user can restyle the figure. Throws FileError when the files
/// cannot be written or gnuplot is missing or fails (the message says how to install it).
void render_png(const std::string& png_path, const std::vector<Panel>& panels, int width = 1000,
                int height_per_panel = 380);

}  // namespace digitus::plot
