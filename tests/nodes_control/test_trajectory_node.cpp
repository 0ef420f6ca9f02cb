// TrajectoryNode over the in-process fake bus: SimClock{k} -> six TrajectoryWindow{k} with the
// scripted ramp (closed form), GraspIntent from the bus, status.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <map>

#include "digitus/common/error.hpp"
#include "digitus/trajectory_node/trajectory_node.hpp"

using namespace digitus;
using Clock = bus::Trigger::Clock;

namespace {
int g_domain = 150;
bus::ParticipantConfig fake_config() {
  bus::ParticipantConfig c;
  c.vendor = bus::Vendor::kFake;
  c.domain_id = g_domain++;
  return c;
}
struct Harness {
  bus::Participant p{fake_config()};
  bus::Writer<bus::SimClock> clock{p};
  bus::Writer<bus::GraspIntent> intent{p};
  bus::Reader<bus::TrajectoryWindow> windows{p, [] {
                                               bus::ReaderOptions<bus::TrajectoryWindow> o;
                                               o.queue_depth = 64;
                                               return o;
                                             }()};
  void tick(std::uint64_t k) {
    bus::SimClock c;
    c.tick = k;
    c.sim_time_s = static_cast<double>(k) * 0.01;
    REQUIRE(clock.write(c) == bus::WriteStatus::kOk);
  }
  std::map<int, bus::TrajectoryWindow> drain() {
    std::map<int, bus::TrajectoryWindow> out;
    bus::TrajectoryWindow w;
    while (windows.take(w)) out[w.finger] = w;
    return out;
  }
};
}  // namespace

TEST_CASE("every SimClock tick gives a window per finger: the script's linear ramp",
          "[trajectory_node]") {
  Harness h;
  const auto lib = trajectory::GraspLibrary::defaults();
  trajectory_node::TrajectoryNode node(
      h.p, lib, trajectory::make_generator_config(lib),
      trajectory::parse_script("2.5,power\n", trajectory::ScriptFormat::kCsv, lib));
  for (std::uint64_t k = 0; k < 400; k += 7) {  // ticks may skip: each window is for its tick
    h.tick(k);
    REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 6);
    const auto ws = h.drain();
    REQUIRE(ws.size() == 6);
    const auto& w = ws.at(1);  // index: 0 -> 100 deg over 2.5..3.5 s (the paper's seed ramp)
    REQUIRE(w.tick == k);
    REQUIRE(w.dt == 0.01);
    REQUIRE(w.setpoints_deg.size == 24);
    for (int i = 0; i < 24; ++i) {
      const double t = static_cast<double>(k + static_cast<std::uint64_t>(i)) * 0.01;
      REQUIRE(w.setpoints_deg[i] == Approx(std::clamp(100.0 * (t - 2.5), 0.0, 100.0)).margin(1e-9));
    }
  }
  // An old or repeated tick is not republished.
  h.tick(10);
  CHECK(node.spin_once(Clock::now() + std::chrono::milliseconds(20)) == 0);
  CHECK(node.make_status().mode == bus::NodeStatus::kRunning);
  CHECK(node.make_status().deadline_misses > 0);  // the skipped ticks are counted
}

TEST_CASE("a GraspIntent from the bus moves the windows toward the grasp's targets",
          "[trajectory_node]") {
  Harness h;
  const auto lib = trajectory::GraspLibrary::defaults();
  trajectory_node::TrajectoryNodeConfig cfg;
  cfg.fingers = {1, 5};
  trajectory_node::TrajectoryNode node(h.p, lib, trajectory::make_generator_config(lib), {}, cfg);
  h.tick(0);
  REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 2);
  auto ws = h.drain();
  CHECK(ws.at(1).setpoints_deg[20] == 0.0);  // at rest, open
  bus::GraspIntent in;
  in.grasp_id = 1;  // power
  in.confidence = 1.0F;
  REQUIRE(h.intent.write(in) == bus::WriteStatus::kOk);
  const auto& power = lib.at(*lib.find("power"));
  for (std::uint64_t k = 1; k < 300; ++k) {
    h.tick(k);
    REQUIRE(node.spin_once(Clock::now() + std::chrono::milliseconds(200)) == 2);
    ws = h.drain();
  }
  CHECK(ws.at(1).setpoints_deg[0] == Approx(power.target_deg[1]));
  CHECK(ws.at(5).setpoints_deg[0] == Approx(power.target_deg[5]));
  in.grasp_id = 200;  // unknown grasp: rejected and counted
  ++in.seq;
  REQUIRE(h.intent.write(in) == bus::WriteStatus::kOk);
  h.tick(300);
  (void)node.spin_once(Clock::now() + std::chrono::milliseconds(200));
  CHECK(node.last_status() == trajectory::TickStatus::kUnknownGrasp);
  CHECK(std::string(node.make_status().text.view()).find("rejected 1") != std::string::npos);
}

TEST_CASE("trajectory node config errors name the field", "[trajectory_node]") {
  trajectory_node::TrajectoryNodeConfig c;
  c.fingers = {1, 1};
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("'fingers'"));
  c.fingers = {7};
  CHECK_THROWS_AS(c.validate(), ConfigError);
}
