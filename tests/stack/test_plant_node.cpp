// PlantCore and PlantNode: actuation rules (ZOH, stale, hold expiry), the CSV log, and a
// lockstep run over the fake bus against an independent loop over plant_sim::Finger.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "digitus/common/error.hpp"
#include "digitus/plant/plant_node.hpp"
#include "digitus/plant_sim/finger.hpp"

using namespace digitus;

namespace {
constexpr std::uint32_t kEpoch = 77;  // the cores below are made with this session id
bus::Actuation act(std::uint64_t tick, double duty_all) {
  bus::Actuation a;
  a.tick = tick;
  a.epoch = kEpoch;
  a.duty_pct.fill(duty_all);
  return a;
}
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}
}  // namespace

TEST_CASE("plant core - lockstep - only the actuation of the current tick is applied") {
  plant::PlantConfig c;
  c.mode = plant::ClockMode::kLockstep;
  plant::PlantCore core(c, plant_sim::default_hand_params(), kEpoch);
  CHECK(core.offer(act(0, 20.0)));
  CHECK(core.has_actuation_for_tick());
  core.step(nullptr);
  CHECK(core.tick() == 1);
  CHECK_FALSE(core.has_actuation_for_tick());
  CHECK_FALSE(core.offer(act(0, 50.0)));  // k-1: stale in lockstep
  CHECK_FALSE(core.offer(act(2, 50.0)));  // future
  CHECK(core.stale() == 2);
  CHECK(core.duty()[0] == 20.0);
  bus::Actuation bad = act(1, 10.0);
  bad.duty_pct[2] = std::nan("");
  CHECK(core.offer(bad));
  CHECK(core.duty()[2] == 0.0);  // non-finite -> the safe state
  bus::EncoderSample e;
  bus::SimClock clk;
  core.sample(e, clk, 42);
  CHECK(e.tick == 1);
  CHECK(clk.sim_time_s == Approx(0.01));
  CHECK(e.counts[0] == core.hand().finger(0).encoder_counts());
}

TEST_CASE("plant core - wall - k-1 accepted - older stale - an expired hold drops to zero") {
  plant::PlantConfig c;
  c.hold_ticks = 2;
  plant::PlantCore core(c, plant_sim::default_hand_params(), kEpoch);
  REQUIRE(core.offer(act(0, 30.0)));
  core.step(nullptr);  // tick 0 with 30
  CHECK(core.offer(act(0, 31.0)));  // late command for k-1: still applied
  core.step(nullptr);               // tick 1 with 31 (held tick 0, age 1)
  CHECK(core.duty()[1] == 31.0);
  CHECK_FALSE(core.offer(act(0, 40.0)));  // k-2: stale
  core.step(nullptr);                     // tick 2: hold of tick 0 is 2 old -> 0
  CHECK(core.duty()[1] == 0.0);
  CHECK(core.holds_expired() == 1);
}

TEST_CASE("plant node - lockstep over fake - reproduces an independent loop on plant_sim::Finger") {
  bus::ParticipantConfig pc;
  pc.vendor = bus::Vendor::kFake;
  pc.domain_id = 203;
  bus::Participant p(pc);
  const std::string log = std::string(DIGITUS_BINARY_DIR) + "/test_plant_node_lockstep.csv";
  plant::PlantConfig c;
  c.mode = plant::ClockMode::kLockstep;
  c.ticks = 50;
  c.log_path = log;
  c.initial_deg.fill(5.0);
  c.logged = {false, false, true, false, false, false};
  c.startup_wait_s = 1.0;
  // A "gateway" that answers every EncoderSample{k} with Actuation{k}: duty a function of k
  // and of the measured counts of the middle finger (closed loop through the bus).
  bus::Writer<bus::Actuation> actuation(p);
  auto duty_of = [](std::uint64_t k, std::int64_t counts) {
    return 40.0 * std::sin(0.2 * static_cast<double>(k)) - 0.1 * static_cast<double>(counts);
  };
  bus::ReaderOptions<bus::EncoderSample> ro;
  ro.on_sample = [&](const bus::EncoderSample& e) {
    bus::Actuation a;
    a.tick = e.tick;
    a.epoch = e.epoch;
    a.duty_pct[2] = duty_of(e.tick, e.counts[2]);
    (void)actuation.write(a);
  };
  bus::Reader<bus::EncoderSample> enc(p, ro);
  // A window for the middle finger so the set point column is filled.
  bus::Writer<bus::TrajectoryWindow> win(p);
  {
    plant::PlantNode node(p, c);
    bus::TrajectoryWindow w;
    w.finger = 2;
    w.tick = 0;
    for (int i = 0; i < 64; ++i) REQUIRE(w.setpoints_deg.push_back(100.0 + i));
    REQUIRE(win.write(w) == bus::WriteStatus::kOk);
    node::StopFlag stop{false};
    CHECK(node.run(stop) == 0);
    CHECK(node.core().tick() == 50);
  }
  // Independent reference: one Finger with the same parameters and the same law.
  const plant_sim::HandParams hp = plant_sim::default_hand_params();
  plant_sim::FingerParams fp = hp.fingers[2];
  fp.battery_v = hp.battery_v;
  fp.supply_resistance_ohm = hp.supply_resistance_ohm;
  fp.step_s = hp.step_s;
  plant_sim::Finger ref(fp, hp.posture, c.seed + 2);
  ref.reset(5.0);
  const auto rows = read_csv(log);
  REQUIRE(rows.size() == 51);
  CHECK(rows[0][0] == "t");
  for (std::uint64_t k = 0; k < 50; ++k) {
    const auto& r = rows[k + 1];
    REQUIRE(r.size() == 7);
    CHECK(r[1] == "middle");
    CHECK(std::stod(r[0]) == Approx(0.01 * static_cast<double>(k)));
    CHECK(std::stod(r[2]) == 100.0 + static_cast<double>(k));
    const double u = duty_of(k, ref.encoder_counts());
    CHECK(std::stod(r[3]) == Approx(ref.measured_deg()).margin(1e-12));
    CHECK(std::stod(r[4]) == Approx(u).margin(1e-12));
    CHECK(std::stod(r[6]) == Approx(ref.energy_j()).margin(1e-12));
    (void)ref.step(u, 0.01);
  }
  CHECK(std::stod(rows[50][3]) > 5.0);  // the finger moved
}

TEST_CASE("plant config - errors name file - line and key") {
  const std::string path = std::string(DIGITUS_BINARY_DIR) + "/test_plant_cfg.yaml";
  {
    std::ofstream f(path);
    f << "mode: lockstep\nticks: 100\ninitial_deg: 3\nfingers: [index]\n";
  }
  plant::PlantConfig c = plant::load_plant_config(path);
  CHECK(c.mode == plant::ClockMode::kLockstep);
  CHECK(c.ticks == 100);
  CHECK(c.initial_deg[4] == 3.0);
  CHECK(c.logged == std::array<bool, 6>{false, true, false, false, false, false});
  {
    std::ofstream f(path);
    f << "ts: 0.01\nmode: turbo\n";
  }
  CHECK_THROWS_WITH(plant::load_plant_config(path),
                    Catch::Contains("line 2") && Catch::Contains("'mode'") &&
                        Catch::Contains("wall, lockstep"));
  {
    std::ofstream f(path);
    f << "tickz: 3\n";
  }
  CHECK_THROWS_WITH(plant::load_plant_config(path), Catch::Contains("'tickz'"));
  {
    std::ofstream f(path);
    f << "hold_ticks: 0\n";
  }
  CHECK_THROWS_WITH(plant::load_plant_config(path), Catch::Contains("hold_ticks"));
}

TEST_CASE("plant core wall - an actuation takes effect when it arrives within the tick") {
  plant::PlantConfig c;
  plant::PlantCore core(c, plant_sim::default_hand_params(), kEpoch);
  REQUIRE(core.offer_at(act(0, 10.0), 0.0));
  core.step(nullptr);                       // tick 0: 10 % over the whole tick
  REQUIRE(core.offer_at(act(1, 60.0), 0.3));  // tick 1: 10 % for 3 ms, then 60 %
  REQUIRE(core.offer_at(act(1, -20.0), 0.8));  // ... and -20 % for the last 2 ms
  core.step(nullptr);
  const plant_sim::HandParams hp = plant_sim::default_hand_params();
  plant_sim::FingerParams fp = hp.fingers[1];
  fp.battery_v = hp.battery_v;
  fp.supply_resistance_ohm = hp.supply_resistance_ohm;
  fp.step_s = hp.step_s;
  plant_sim::Finger ref(fp, hp.posture, c.seed + 1);
  (void)ref.step(10.0, 0.01);
  (void)ref.step(10.0, 0.003);
  (void)ref.step(60.0, 0.005);
  (void)ref.step(-20.0, 0.002);
  CHECK(core.hand().finger(1).true_deg() == Approx(ref.true_deg()).margin(1e-12));
  CHECK(core.hand().finger(1).energy_j() == Approx(ref.energy_j()).margin(1e-12));
  CHECK(core.duty()[1] == -20.0);
}
