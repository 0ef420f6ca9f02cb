// Smoke tests of the programs: digitus-ident on the real DC-motor log (report keys, model file
// loadable by the GPC) and digitus-bench-ident with a tiny size (JSON keys only, no timing
// assertions: benchmarks are never tests).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <string>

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
