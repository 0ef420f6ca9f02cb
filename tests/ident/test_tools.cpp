// Smoke tests of the programs: digitus-ident on the real DC-motor log (report keys, model file
// loadable by the GPC) and digitus-bench-ident with a tiny size (JSON keys only, no timing
// assertions: benchmarks are never tests).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "digitus/controller/carima.hpp"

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
TEST_CASE("digitus-ident identifies the DC motor with all four methods", "[tool]") {
  const std::string data = std::string(DIGITUS_SHARED_DATA) + "/dcmotor_prbs_open_exp.csv";
  if (!std::ifstream(data)) {
    WARN("shared data missing, test skipped: " << data);
    return;
  }
  const std::string out = std::string(DIGITUS_BINARY_DIR) + "/test_ident_tool";
  const std::string cmd = std::string("'") + DIGITUS_IDENT_TOOL + "' --data '" + data +
                          "' --method all --json '" + out + "_report.json' --model '" + out +
                          "_model.json' > '" + out + "_stdout.txt' 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto j = read_json(out + "_report.json");
  REQUIRE(j.at("models").size() == 4);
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

#ifdef DIGITUS_BENCH_IDENT
TEST_CASE("digitus-bench-ident prints the JSON keys of the issue", "[bench]") {
  const std::string out = std::string(DIGITUS_BINARY_DIR) + "/test_ident_bench.json";
  const std::string cmd =
      std::string("'") + DIGITUS_BENCH_IDENT + "' --json --reps 1 --scale 0.02 > '" + out + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto j = read_json(out);
  for (const char* k : {"arx_100k_ms", "oe_10k_ms", "pem_10k_ms", "n4sid_10k_ms"}) {
    CHECK(j.contains(k));
    CHECK(j.at(k).is_number());
  }
}
#endif
