#include "digitus/plot/plot.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::plot {
namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void render_png(const std::string& png_path, const std::vector<Panel>& panels, int width,
                int height_per_panel) {
  const std::string dat = png_path + ".dat", gp = png_path + ".gp";
  {
    std::ofstream d(dat);
    if (!d) throw FileError("cannot write plot data " + dat);
    d.precision(10);
    int block = 0;
    for (const auto& p : panels) {
      for (const auto& s : p.series) {
        d << "# block " << block++ << ": " << s.label << "\n";
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
          d << s.x[i] << " " << s.y[i] << "\n";
        }
        d << "\n\n";
      }
    }
  }
  std::ofstream g(gp);
  if (!g) throw FileError("cannot write plot script " + gp);
  g << "set terminal pngcairo size " << width << "," << height_per_panel * panels.size()
    << " noenhanced font 'sans,10'\n"
    << "set output " << quote(png_path) << "\n"
    << "set grid\nset key outside right top\n"
    << "set multiplot layout " << panels.size() << ",1\n";
  int block = 0;
  for (const auto& p : panels) {
    g << "set title " << quote(p.title) << "\nset xlabel " << quote(p.xlabel) << "\nset ylabel "
      << quote(p.ylabel) << "\n";
    if (p.xmin != 0 || p.xmax != 0) {
      g << "set xrange [" << p.xmin << ":" << p.xmax << "]\n";
    } else if (p.boxes && !p.xtics.empty()) {
      g << "set xrange [-0.6:" << static_cast<double>(p.xtics.size()) - 0.4 << "]\n";
    } else {
      g << "set autoscale x\n";
    }
    g << (p.logy ? "set logscale y\nset format y \"%g\"\n" : "unset logscale y\nset format y\n");
    if (p.boxes) {
      g << "set boxwidth " << p.box_width << " absolute\nset style fill solid 0.8 border -1\n";
    } else {
      g << "set style fill empty\n";
    }
    if (!p.xtics.empty()) {
      g << "set xtics (";
      for (std::size_t i = 0; i < p.xtics.size(); ++i)
        g << (i ? ", " : "") << quote(p.xtics[i].second) << " " << p.xtics[i].first;
      g << ")\n";
    } else {
      g << "set xtics autofreq\n";
    }
    g << "plot ";
    for (std::size_t i = 0; i < p.series.size(); ++i) {
      const Series& s = p.series[i];
      g << (i ? ", " : "") << quote(dat) << " index " << block++ << " with " << s.style
        << " lw 1.5";
      if (!s.color.empty()) g << " lc rgb " << quote(s.color);
      if (s.dash) g << " dt 2";
      g << " title " << quote(s.label);
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  g.close();
  const std::string cmd = "gnuplot " + quote(gp) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    throw FileError("gnuplot failed (exit " + std::to_string(rc) + ") on " + gp +
                    "; install it with `apt-get install gnuplot-nox` (deploy/install-deps.sh)");
  }
}

}  // namespace digitus::plot
