// Smoke tests of the programs: digitus-ident on the real DC-motor log (report keys, model file
// loadable by the GPC) and digitus-bench-ident with a tiny size (JSON keys only, no timing
// assertions: benchmarks are never tests).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <fstream>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "digitus/controller/carima.hpp"
#include "helpers.hpp"

namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  nlohmann::json j;
  in >> j;
  return j;
}

}  // namespace

#ifdef DIGITUS_IDENT_TOOL
TEST_CASE("digitus-ident identifies the DC motor with all five methods", "[tool]") {
  const std::string data = digitus::ident::test::dcmotor_recording_or_skip();
  if (data.empty()) return;
  const std::string out = std::string(DIGITUS_BINARY_DIR) + "/test_ident_tool";
  const std::string cmd = std::string("'") + DIGITUS_IDENT_TOOL + "' --data '" + data +
                          "' --method all --json '" + out + "_report.json' --model '" + out +
                          "_model.json' > '" + out + "_stdout.txt' 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto j = read_json(out + "_report.json");
  REQUIRE(j.at("models").size() == 5);  // arx oe pem bj n4sid
  for (const auto& m : j.at("models")) {
    for (const char* k : {"method", "A", "B", "nk", "fit_id", "fit_val", "poles", "dc_gain",
                          "residual_whiteness_ok"}) {
      CHECK(m.contains(k));
    }
  }
  const auto model = digitus::controller::load_model(out + "_model.json");
  CHECK(model.nk == 1);
  CHECK(model.ts == Approx(0.02));
  // A malformed command line fails with a non-zero exit code.
  const std::string bad = std::string("'") + DIGITUS_IDENT_TOOL + "' --data /nonexistent.csv > /dev/null 2>&1";
  CHECK(std::system(bad.c_str()) != 0);
}
#endif

#ifdef DIGITUS_IDENT_TOOL
TEST_CASE("digitus-ident --integrating writes position fits and the plots", "[tool]") {
  // Type-1 plant: increments 0.5 dy(t-1) + 0.02 u(t-1), position logged with +-0.005 seeded
  // noise (so that the order search has something to discriminate); seeded binary input.
  const std::string out = std::string(DIGITUS_BINARY_DIR) + "/test_ident_tool_int";
  for (const auto& [name, seed] : {std::pair<std::string, unsigned>{"id", 1u}, {"val", 2u}}) {
    std::ofstream f(out + "_" + name + ".csv");
    f.precision(17);
    f << "time,duty,angle\n";
    unsigned s = seed;
    double dy = 0.0, pos = 0.0, u = 20.0;
    for (int k = 0; k < 1500; ++k) {
      s = s * 1103515245u + 12345u;  // LCG: seeded, reproducible
      const double noise = 0.01 * (static_cast<double>((s >> 8) & 0xffffu) / 65535.0 - 0.5);
      f << 0.01 * k << "," << u << "," << pos + noise << "\n";
      dy = 0.5 * dy + 0.02 * u;
      pos += dy;
      s = s * 1103515245u + 12345u;  // LCG: seeded, reproducible
      if (k % 5 == 4) u = ((s >> 16) & 1u) ? 20.0 : -20.0;
    }
  }
  const std::string cmd = std::string("'") + DIGITUS_IDENT_TOOL + "' --data '" + out +
                          "_id.csv' --validation '" + out + "_val.csv' --time-col time " +
                          "--input-col duty --output-col angle --integrating --no-detrend --search " +
                          "--na-max 2 --nb-max 2 --nk-max 2 --method arx,oe --json '" + out +
                          "_report.json' --model '" + out + "_model.json' --plot '" + out +
                          "_plots' > '" + out + "_stdout.txt' 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto j = read_json(out + "_report.json");
  CHECK(j.at("integrating") == true);
  // The delay is found; na may come out 2: differencing the noisy position colours the
  // equation error, and an extra ARX pole models it (the reason OE/IV exist).
  CHECK(j.at("order_search").at("best").at("nk") == 1);
  for (const auto& m : j.at("models")) {
    REQUIRE(m.contains("fit_val_position"));
    // Not 100 %: the simulation starts from rest, and the first increment is lost to the
    // differencing, so the simulated position carries a constant offset.
    CHECK(m.at("fit_val_position").get<double>() > 90.0);
  }
  const auto model = digitus::controller::load_model(out + "_model.json");
  CHECK(model.integrating);
  CHECK(std::ifstream(out + "_plots/validation.png").good());
  CHECK(std::ifstream(out + "_plots/residuals.png").good());
}
#endif

#ifdef DIGITUS_IDENT_TOOL
namespace {

// The tool's output, one file per test process: CTest runs this executable's test cases as
// separate tests in parallel (-j2), and a shared file let one case read the other's output.
std::string tool_output_path() {
  static const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_ident_tool_err." +
                                  std::to_string(::getpid()) + ".txt";
  static const struct RemoveAtExit {
    ~RemoveAtExit() { std::remove(path.c_str()); }
  } remove_at_exit;
  return path;
}

int run_tool(const std::string& args) {
  const std::string cmd = std::string("'") + DIGITUS_IDENT_TOOL + "' " + args + " > '" +
                          tool_output_path() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string tool_output() {
  std::ifstream in(tool_output_path());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A t,u,y log written out: u from `u_of(k)`, y from `y_of(k, u)`.
template <class U, class Y>
std::string write_log(const std::string& name, int rows, U&& u_of, Y&& y_of) {
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_ident_" + name + ".csv";
  std::ofstream f(path);
  f.precision(17);
  f << "t,u,y\n";
  for (int k = 0; k < rows; ++k) {
    const double u = u_of(k);
    f << 0.01 * k << "," << u << "," << y_of(k, u) << "\n";
  }
  return path;
}

double prbs_like(int k) { return ((k * 7919 + (k >> 3) * 104729) % 13) < 6 ? -1.0 : 1.0; }

}  // namespace

TEST_CASE("digitus-ident N4SID options: weighting, horizon, feedthrough, x0, report keys",
          "[tool][n4sid]") {
  const std::string data = digitus::ident::test::dcmotor_recording_or_skip();
  if (data.empty()) return;
  const std::string rep = std::string(DIGITUS_BINARY_DIR) + "/test_ident_n4sid.json";
  REQUIRE(run_tool("--data '" + data + "' --method n4sid --n4sid-order 1 --weighting cva "
                   "--horizon 4 --x0 estimate --json '" + rep + "'") == 0);
  auto j = read_json(rep);
  const auto& m = j.at("models").at(0);
  CHECK(m.at("n4sid").at("weighting") == "cva");
  CHECK(m.at("n4sid").at("horizon") == 4);
  CHECK(m.at("n4sid").at("horizon_choice") == "given");
  CHECK(m.at("n4sid").at("order") == 1);
  CHECK(m.at("n4sid").at("stabilised") == false);
  CHECK(m.contains("fit_val_x0"));
  CHECK(m.at("A").size() == 2);
  CHECK(tool_output().find("val (x0)") != std::string::npos);
  // --feedthrough: D estimated, nk = 0, two B coefficients at order 1; the model file refuses it.
  REQUIRE(run_tool("--data '" + data + "' --method n4sid --n4sid-order 1 --feedthrough --json '" +
                   rep + "'") == 0);
  j = read_json(rep);
  CHECK(j.at("models").at(0).at("nk") == 0);
  CHECK(j.at("models").at(0).at("B").size() == 2);
  CHECK(j.at("models").at(0).at("n4sid").at("feedthrough") == true);
  CHECK(run_tool("--data '" + data + "' --method n4sid --feedthrough --model '" + rep +
                 ".model'") == 2);
  CHECK(tool_output().find("nk >= 1") != std::string::npos);
  // Automatic order and horizon are reported as such.
  REQUIRE(run_tool("--data '" + data + "' --method n4sid --json '" + rep + "'") == 0);
  j = read_json(rep);
  CHECK(j.at("models").at(0).at("n4sid").at("order_choice") != "given");
  CHECK(j.at("models").at(0).at("n4sid").at("horizon_scores").size() >= 2);
}

TEST_CASE("digitus-ident: bad input exits 2 with a clear message, a non-finite result exits 1",
          "[tool][errors]") {
  const auto noise = [](int k, double) { return std::sin(1.7 * k) * std::cos(0.37 * k * k); };
  const std::string constant = write_log("constant", 300, [](int) { return 2.5; }, noise);
  CHECK(run_tool("--data '" + constant + "'") == 2);
  CHECK(tool_output().find("input u is constant") != std::string::npos);

  double state = 0.0;
  const std::string ok = write_log("short", 60, prbs_like, [&](int, double u) {
    const double y = state;
    state = 0.6 * state + u;
    return y;
  });
  CHECK(run_tool("--data '" + ok + "' --method n4sid --n4sid-order 20") == 2);
  CHECK(tool_output().find("too few") != std::string::npos);
  CHECK(run_tool("--data '" + ok + "' --method n4sid --n4sid-order 2 --horizon 2") == 2);
  CHECK(tool_output().find("horizon 2") != std::string::npos);
  CHECK(run_tool("--data '" + ok + "' --method n4sid --horizon 1") == 2);
  CHECK(run_tool("--data '" + ok + "' --weighting w3") == 2);
  CHECK(run_tool("--data '" + ok + "' --x0 maybe") == 2);
  CHECK(run_tool("--data '" + ok + "' --n4sid-order two") == 2);

  // Finite data whose squares overflow: the fits are not finite -> exit 1, naming them.
  const std::string huge = write_log("huge", 300, prbs_like,
                                     [](int k, double u) { return (k % 3 ? 1e300 : -1e300) * u; });
  CHECK(run_tool("--data '" + huge + "' --method arx") == 1);
  CHECK(tool_output().find("non-finite") != std::string::npos);
}
#endif

#ifdef DIGITUS_BENCH_IDENT
TEST_CASE("digitus-bench-ident prints the JSON keys of the issue", "[bench]") {
  const std::string out = std::string(DIGITUS_BINARY_DIR) + "/test_ident_bench.json";
  const std::string cmd =
      std::string("'") + DIGITUS_BENCH_IDENT + "' --json --reps 1 --scale 0.02 > '" + out + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto j = read_json(out);
  for (const char* k : {"arx_100k_ms", "oe_10k_ms", "pem_10k_ms", "n4sid_10k_ms", "bj_10k_ms",
                        "n4sid_n4sid_10k_ms", "n4sid_cva_10k_ms",
                        "n4sid_horizon_given_10k_ms"}) {
    CHECK(j.contains(k));
    CHECK(j.at(k).is_number());
  }
}
#endif
