// Open-loop identification experiment on the simulated finger, as in the paper (section 4.1,
// fig. 3): a PRBS duty of +-amplitude %, the encoder sampled every Ts. Writes `t,u,y,deg`
// CSV (u duty %, y encoder counts, deg the measured angle) and, with --png, a gnuplot plot.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "digitus/common/error.hpp"
#include "digitus/plant_sim/hand.hpp"

using namespace digitus::plant_sim;

int main(int argc, char** argv) {
  CLI::App app{"Simulated finger under a PRBS duty (open loop); writes t,u,y,deg CSV"};
  std::string params_path, finger_name = "index", posture_name = "palm_perpendicular";
  std::string out = "plant_prbs.csv", png;
  double seconds = 20.0, ts = 0.01, amplitude = 20.0, bit_s = 0.2, start_deg = 50.0;
  std::uint64_t seed = 1;
  app.add_option("--params", params_path, "hand YAML (default: embedded defaults)");
  app.add_option("--finger", finger_name, "thumb|index|middle|ring|little|thumb_abduction");
  app.add_option("--posture", posture_name, "palm_up|palm_down|palm_perpendicular");
  app.add_option("--seconds", seconds, "experiment length, s")->check(CLI::PositiveNumber);
  app.add_option("--ts", ts, "sample time, s")->check(CLI::PositiveNumber);
  app.add_option("--amplitude", amplitude, "PRBS level, % duty")->check(CLI::Range(0.0, 100.0));
  app.add_option("--bit", bit_s, "PRBS bit length, s")->check(CLI::PositiveNumber);
  app.add_option("--start", start_deg, "initial angle, deg");
  app.add_option("--seed", seed, "noise seed");
  app.add_option("--out", out, "CSV output");
  app.add_option("--png", png, "also plot to this PNG with gnuplot");
  bool dump = false;
  app.add_flag("--dump-params", dump, "print the parameters (YAML) and exit");
  CLI11_PARSE(app, argc, argv);

  try {
    const HandParams hp =
        params_path.empty() ? default_hand_params() : load_hand_params(params_path);
    if (dump) {
      std::cout << to_yaml(hp);
      return 0;
    }
    const std::size_t id = finger_id(finger_name);
    Hand hand(hp, seed);
    hand.set_posture(parse_posture(posture_name));
    Finger& f = hand.finger(id);
    f.reset(start_deg);

    std::ofstream csv(out);
    if (!csv) {
      throw digitus::FileError(out + ": cannot write");
    }
    csv << "t,u,y,deg\n";
    std::uint16_t lfsr = 0x1FF;  // 9-bit maximal-length LFSR, x^9 + x^5 + 1
    const long samples_per_bit = std::max(1L, std::lround(bit_s / ts));
    const long n = std::lround(seconds / ts);
    double u = amplitude;
    for (long k = 0; k < n; ++k) {
      if (k % samples_per_bit == 0) {
        const std::uint16_t bit = ((lfsr >> 8) ^ (lfsr >> 4)) & 1U;
        lfsr = static_cast<std::uint16_t>(((lfsr << 1) | bit) & 0x1FF);
        u = bit ? amplitude : -amplitude;
        // Keep the finger inside its range: the paper's experiment stays off the stops.
        if (f.true_deg() > f.params().max_deg - 15.0) {
          u = -amplitude;
        }
        if (f.true_deg() < f.params().min_deg + 15.0) {
          u = amplitude;
        }
      }
      csv << k * ts << ',' << u << ',' << f.encoder_counts() << ',' << f.measured_deg() << '\n';
      (void)f.step(u, ts);  // y(k) sampled before u(k) acts: the one-sample delay of the ZOH
    }
    csv.close();
    std::cout << "wrote " << out << " (" << n << " samples); energy " << f.energy_j() << " J\n";
    if (!png.empty()) {
      const std::string gp = out + ".gp";
      std::ofstream g(gp);
      g << "set terminal pngcairo size 1000,600\nset output '" << png << "'\n"
        << "set datafile separator ','\nset termoption noenhanced\nset multiplot layout 2,1\n"
        << "set ylabel 'encoder counts'\nplot '" << out << "' every ::1 using 1:3 with steps "
        << "title '" << finger_name << ", " << posture_name << "'\n"
        << "set ylabel 'duty %'\nset yrange [-1.2*" << amplitude << ":1.2*" << amplitude
        << "]\nset xlabel 't (s)'\nplot '" << out
        << "' every ::1 using 1:2 with steps title 'PRBS'\nunset multiplot\n";
      g.close();
      if (std::system(("gnuplot " + gp).c_str()) != 0) {
        std::cerr << "gnuplot failed on " << gp << "\n";
        return 1;
      }
      std::cout << "plotted " << png << "\n";
    }
  } catch (const digitus::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
