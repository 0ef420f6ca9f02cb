// The pure parts of digitus-commission (docs/commissioning.md): the excitation and its log,
// option checks, the hand-side filter of a manifest, the REPORT entry.
#include <cmath>

#include <catch2/catch.hpp>

#include <algorithm>

#include "digitus/commission/experiment.hpp"
#include "digitus/commission/hand_side.hpp"
#include "digitus/common/error.hpp"
#include "digitus/plant_sim/finger.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/sim/identify.hpp"

using namespace digitus;

namespace {
commission::ExperimentOptions short_experiment() {
  commission::ExperimentOptions ex;
  ex.samples = 600;
  return ex;
}
sim::IdentifyExperiment offline_of(const commission::ExperimentOptions& ex) {
  sim::IdentifyExperiment o;
  o.ts = ex.ts;
  o.samples = ex.samples;
  o.guard_low_deg = ex.guard_low_deg;
  o.guard_high_deg = ex.guard_high_deg;
  o.prbs.clock_period = ex.clock_period;
  o.prbs.register_length = ex.register_length;
  o.prbs.seed = ex.seed;
  o.prbs.low = -ex.amplitude_pct;
  o.prbs.high = ex.amplitude_pct;
  return o;
}
}  // namespace

TEST_CASE("a finger driven tick by tick by FingerExperiment logs what the offline protocol logs") {
  // The offline experiment (sim::identify_finger) runs the plant inside ident::run_experiment;
  // here the same finger is stepped by hand the way the stack does it: state y(k) in, u(k) out.
  const auto ex = short_experiment();
  const plant_sim::HandParams hand = plant_sim::default_hand_params();
  const auto fp = hand.finger(1);
  const sim::IdentifyResult off = sim::identify_finger(fp, offline_of(ex));
  const ident::Dataset& ref = off.logs.at("palm_perpendicular");
  plant_sim::Finger finger(fp, plant_sim::Posture::kPalmPerpendicular, 1);
  finger.reset(55.0);
  commission::FingerExperiment e(ex.excitation(), ex);
  while (!e.done()) {
    const double u = e.on_state(finger.measured_deg());
    (void)finger.step(u, ex.ts);
  }
  const ident::Dataset d = e.dataset("test");
  REQUIRE(d.size() == ref.size());
  // The last input is logged, never applied offline: compare the rows that act.
  for (Eigen::Index k = 0; k + 1 < d.size(); ++k) {
    INFO("row " << k);
    REQUIRE(d.y[k] == ref.y[k]);
    REQUIRE(d.u[k] == ref.u[k]);
  }
  // The guard acted at least once (the finger wanders under an open-loop PRBS) and every
  // applied input is +-amplitude.
  for (Eigen::Index k = 0; k < d.size(); ++k) REQUIRE(std::abs(d.u[k]) == ex.amplitude_pct);
}

TEST_CASE("the guard flips an excitation that pushes out of the joint range") {
  auto ex = short_experiment();
  const std::vector<double> x(static_cast<std::size_t>(ex.samples), 20.0);  // always closing
  commission::FingerExperiment e(x, ex);
  CHECK(e.on_state(50.0) == 20.0);
  CHECK(e.on_state(ex.guard_high_deg + 1) == -20.0);  // above the guard: opening only
  CHECK(e.on_state(ex.guard_low_deg - 1) == 20.0);    // below: closing is allowed
  CHECK(e.on_state(std::nan("")) == 0.0);             // no reading: no push
}

TEST_CASE("missed ticks repeat the held duty and interpolate the position") {
  auto ex = short_experiment();
  std::vector<double> x(static_cast<std::size_t>(ex.samples), 20.0);
  commission::FingerExperiment e(x, ex);
  (void)e.on_state(40.0);
  e.on_missed_tick();
  e.on_missed_tick();
  (void)e.on_state(46.0);
  const ident::Dataset d = e.dataset("gaps");
  REQUIRE(e.recorded() == 4);
  CHECK(e.gaps() == 2);
  CHECK(d.y[1] == Approx(42.0));
  CHECK(d.y[2] == Approx(44.0));
  CHECK(d.u[1] == 20.0);
  CHECK(d.u[2] == 20.0);
}

TEST_CASE("the applied duty the gateway reports replaces the asked one in the log") {
  auto ex = short_experiment();
  std::vector<double> x(static_cast<std::size_t>(ex.samples), 20.0);
  commission::FingerExperiment e(x, ex);
  (void)e.on_state(50.0);
  e.set_applied(12.5);          // the rate limit held 12.5 % over [0, 1)
  e.set_applied(std::nan(""));  // not reported: unchanged
  (void)e.on_state(50.1);
  CHECK(e.dataset("a").u[0] == 12.5);
}

TEST_CASE("bad commissioning options are refused naming the option") {
  auto bad = [](auto change, const std::string& word) {
    commission::ExperimentOptions ex;
    change(ex);
    try {
      ex.validate();
      FAIL("accepted");
    } catch (const ConfigError& e) {
      CHECK(std::string(e.what()).find(word) != std::string::npos);
    }
  };
  bad([](auto& e) { e.amplitude_pct = 0; }, "--amplitude");
  bad([](auto& e) { e.amplitude_pct = 150; }, "--amplitude");
  bad([](auto& e) { e.samples = 10; }, "--samples");
  bad([](auto& e) { e.clock_period = 0; }, "--clock-period");
  bad([](auto& e) { e.guard_low_deg = 90; }, "--guard");
  bad([](auto& e) { e.ts = -1; }, "--ts");
  bad([](auto& e) { e.lowpass_hz = 60; }, "--lowpass");
  CHECK_THROWS_AS(commission::parse_fingers("index,pinky"), ConfigError);
  CHECK_THROWS_AS(commission::parse_fingers("index,index"), ConfigError);
  CHECK_THROWS_AS(commission::parse_fingers(""), ConfigError);
  CHECK(commission::parse_fingers("middle,index") == std::vector<std::size_t>{2, 1});
  CHECK(commission::parse_fingers("all").size() == 6);
  CHECK_THROWS_AS(commission::parse_postures("palm_up,sideways"), ConfigError);
  CHECK_THROWS_AS(commission::parse_postures("palm_up,palm_up"), ConfigError);
  CHECK(commission::parse_postures("palm_down").size() == 1);
}

TEST_CASE(
    "the hand side of a manifest is its plant and gateway, without the others' dependencies") {
  const std::string yaml = R"(
nodes:
  - {name: model, executable: digitus-sim, bus_args: false, oneshot: true}
  - {name: gateway, executable: /x/digitus-gateway, depends_on: [model]}
  - {name: controllers, executable: digitus-finger, depends_on: [model, gateway]}
  - {name: plant, executable: digitus-plant, depends_on: [gateway, controllers], ends_run: true}
)";
  const auto m = commission::hand_side(launch::parse_manifest(yaml, "test.yaml"));
  REQUIRE(m.nodes.size() == 2);
  CHECK(m.nodes[0].name == "gateway");
  CHECK(m.nodes[0].depends_on.empty());
  CHECK(m.nodes[1].name == "plant");
  CHECK(m.nodes[1].depends_on == std::vector<std::string>{"gateway"});
  CHECK_FALSE(m.nodes[1].ends_run);
  CHECK_THROWS_AS(commission::hand_side(launch::parse_manifest(
                      "nodes:\n  - {name: c, executable: digitus-finger}\n", "t.yaml")),
                  ConfigError);
}

TEST_CASE("the REPORT entry of a finger lists every method with its fits and poles") {
  // A known integrating system: increments A dy = B u, poles 0.8 and 0.5, multilevel input.
  ident::MultilevelOptions mo;
  mo.levels = {-20, -10, 0, 10, 20};
  mo.clock_period = 8;
  const auto u = ident::multilevel(mo, 3000);
  std::vector<double> y(u.size(), 0.0), dy(u.size(), 0.0);
  for (std::size_t k = 2; k < u.size(); ++k) {
    dy[k] = 1.3 * dy[k - 1] - 0.4 * dy[k - 2] + 0.02 * u[k - 1] + 0.01 * u[k - 2];
    y[k] = y[k - 1] + dy[k];
  }
  ident::Dataset d;
  d.u = Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  d.y = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  commission::ExperimentOptions ex;
  ex.postures = {"palm_up"};
  ex.lowpass_hz = 0;
  ident::Options io;
  io.lowpass_hz = 0;
  const auto r = commission::identify_logs({{"palm_up", d}}, ex, io);
  const auto j = commission::finger_report(r, "m.json");
  REQUIRE(j.at("models").size() == 4);
  for (const auto& m : j.at("models")) {
    for (const char* k : {"method", "fit_id", "fit_val", "fit_val_position", "poles"})
      REQUIRE(m.contains(k));
    // Noise-free: every method finds the poles 0.8 and 0.5.
    std::vector<double> re;
    for (const auto& p : m.at("poles")) re.push_back(p.at(0).get<double>());
    std::sort(re.begin(), re.end());
    CHECK(re.at(0) == Approx(0.5).margin(0.02));
    CHECK(re.at(1) == Approx(0.8).margin(0.02));
  }
  CHECK(j.at("model_file") == "m.json");
  CHECK(j.at("selected").is_string());
}
