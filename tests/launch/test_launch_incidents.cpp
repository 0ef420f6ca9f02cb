// IncidentLog (tools/digitus-launch/incidents.hpp): flight recorder lines of three synthetic
// processes (plant, gateway, controllers) with hop times the test chooses, joined into
// incidents; the expected gaps, processes and rusage sums are the test's own numbers. Then
// the real FlightRecorder's lines through the same join, and the supervisor keeping flight
// lines out of the terminal but in the log file.
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "digitus/launch/incidents.hpp"
#include "digitus/launch/supervisor.hpp"
#include "digitus/node/flight_recorder.hpp"

using digitus::launch::IncidentLog;
using nlohmann::json;

namespace {

constexpr std::uint64_t kBase = 5'000'000'000ull;  // CLOCK_MONOTONIC ns of tick 0
constexpr std::uint64_t kTs = 10'000'000ull;       // 10 ms
std::uint64_t T(std::uint64_t k, double us) {
  return kBase + k * kTs + static_cast<std::uint64_t>(us * 1000.0);
}

std::string line(const std::string& node, std::uint64_t tick, const std::string& cause, int count,
                 const json& ticks) {
  json j = {{"node", node},
            {"pid", 4242},
            {"incident",
             {{"tick", tick},
              {"last_tick", tick},
              {"cause", cause},
              {"t_ns", T(tick, 0)},
              {"count", count},
              {"causes", {{{"cause", cause}, {"count", count}}}}}},
            {"ticks", ticks}};
  return "flight: " + j.dump();
}

json rusage(json t, std::uint64_t nivcsw, double cpu_us, std::uint64_t ru_ns) {
  t["nivcsw"] = nivcsw;
  t["nvcsw"] = 2;
  t["minflt"] = 0;
  t["majflt"] = 0;
  t["cpu_us"] = cpu_us;
  t["ru_ns"] = ru_ns;
  return t;
}

// A normal tick k of each process (us after the tick's start), and tick kSlow where the
// controllers receive FingerState 23.4 ms late (preempted: nivcsw 3), and the gateway never
// gets the command of that tick (it came after the deadline).
constexpr std::uint64_t kSlow = 827;

json gateway_ticks(std::uint64_t from, std::uint64_t to) {
  json a = json::array();
  for (std::uint64_t k = from; k <= to; ++k) {
    json t = {{"tick", k},
              {"encoder_received", T(k, 100)},
              {"state_written", T(k, 150)},
              {"actuation_written", T(k, 450)}};
    if (k != kSlow) {
      t["command_received"] = T(k, 400);
      t["command_received_n"] = 6;
    }
    a.push_back(rusage(t, 0, 40, T(k, 460)));
  }
  return a;
}

json controller_ticks(std::uint64_t from, std::uint64_t to, double step_us = 140,
                      std::uint64_t nivcsw_slow = 3, double cpu_slow = 900) {
  json a = json::array();
  for (std::uint64_t k = from; k <= to; ++k) {
    // FingerState received (us after the tick's start): 23.55 ms late in the slow tick; the
    // next two, written meanwhile, are received after the slow tick's step, in order.
    const double end_slow = 23'550 + 30 + step_us;  // the slow tick's rusage sample
    double r = 200;
    if (k == kSlow) r = 23'550;
    if (k == kSlow + 1) r = end_slow + 100 - 10'000;
    if (k == kSlow + 2) r = end_slow + 300 - 20'000;
    const double s = k == kSlow ? step_us : 140;
    json t = {{"tick", k},
              {"state_received", T(k, r)},
              {"step_start", T(k, r + 10)},
              {"step_end", T(k, r + 10 + s)},
              {"command_written", T(k, r + 20 + s)}};
    t["command_written_n"] = 6;
    a.push_back(
        rusage(t, k == kSlow ? nivcsw_slow : 0, k == kSlow ? cpu_slow : 150, T(k, r + 30 + s)));
  }
  return a;
}

json plant_ticks(std::uint64_t from, std::uint64_t to) {
  json a = json::array();
  for (std::uint64_t k = from; k <= to; ++k) {
    json t = {{"tick", k},
              {"timer_wake", T(k, 0)},
              {"encoder_written", T(k, 50)},
              {"actuation_received", T(k, 500)},
              {"late_ns", 1000}};
    a.push_back(t);
  }
  return a;
}

const json* find_hop(const json& timeline, const std::string& node, const std::string& hop,
                     std::uint64_t tick) {
  for (const auto& e : timeline) {
    if (e["node"] == node && e["hop"] == hop && e["tick"] == tick) return &e;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("incidents: dumps of two processes near one tick are one incident, with its timeline") {
  IncidentLog log;
  CHECK(log.add("gateway",
                line("gateway", kSlow, "deadline index", 6, gateway_ticks(kSlow - 30, kSlow + 4))));
  CHECK(log.add("controllers", line("controllers", kSlow + 1, "late 23.4ms", 1,
                                    controller_ticks(kSlow - 30, kSlow + 5))));
  CHECK_FALSE(log.add("gateway", "[gateway] finger index: mode 1 -> 2"));  // an ordinary line
  CHECK(log.dumps() == 2);
  const json r = log.incidents_report();
  REQUIRE(r["incident_count"] == 1);
  const json& inc = r["incidents"][0];
  CHECK(inc["tick"] == kSlow);
  CHECK(inc["last_tick"] == kSlow + 1);
  REQUIRE(inc["causes"].size() == 2);
  CHECK(inc["causes"][0] == json{{"node", "gateway"}, {"cause", "deadline index"}, {"count", 6}});
  CHECK(inc["causes"][1] == json{{"node", "controllers"}, {"cause", "late 23.4ms"}, {"count", 1}});

  // Timeline: ticks kSlow-2 .. kSlow+1+2, every hop of both processes, sorted by time within
  // a tick, t_us from the tick's first hop (the gateway's encoder_received at 100 us).
  const json& tl = inc["timeline"];
  std::set<std::uint64_t> ticks;
  for (const auto& e : tl) ticks.insert(e["tick"].get<std::uint64_t>());
  CHECK(ticks ==
        std::set<std::uint64_t>{kSlow - 2, kSlow - 1, kSlow, kSlow + 1, kSlow + 2, kSlow + 3});
  for (std::size_t i = 1; i < tl.size(); ++i) {
    if (tl[i]["tick"] == tl[i - 1]["tick"]) {
      CHECK(tl[i]["t_us"].get<double>() >= tl[i - 1]["t_us"].get<double>());
    }
  }
  const json* sr = find_hop(tl, "controllers", "state_received", kSlow);
  REQUIRE(sr);
  CHECK((*sr)["t_us"].get<double>() == Approx(23'550 - 100));
  const json* cr = find_hop(tl, "gateway", "command_received", kSlow - 1);
  REQUIRE(cr);
  CHECK((*cr)["t_us"].get<double>() == Approx(400 - 100));
  CHECK((*cr)["count"] == 6);
  CHECK_FALSE(find_hop(tl, "gateway", "command_received", kSlow));

  // The missing hop: the gateway got no command for the slow tick (it has them elsewhere).
  REQUIRE(inc["missing"].size() == 1);
  CHECK(inc["missing"][0] ==
        json{{"tick", kSlow}, {"node", "gateway"}, {"hop", "command_received"}});

  // The verdict: state_written (gateway, 150 us) -> state_received (controllers, 23550 us).
  const json& v = inc["verdict"];
  CHECK(v["tick"] == kSlow);
  CHECK(v["from"] == json{{"node", "gateway"}, {"hop", "state_written"}});
  CHECK(v["to"] == json{{"node", "controllers"}, {"hop", "state_received"}});
  CHECK(v["node"] == "controllers");
  CHECK(v["gap_us"].get<double>() == Approx(23'550 - 150));
  CHECK(v["off_cpu"] == true);
  CHECK(v["rusage"]["nivcsw"] == 3);  // only the slow tick's sample covers the gap
  CHECK(v["rusage"]["cpu_us"].get<double>() == Approx(900));
  CHECK(v["step_wall_us"].get<double>() == Approx(140));

  const std::string s = digitus::launch::format_incidents(r);
  CHECK_THAT(s, Catch::Contains("incident at tick 827") &&
                    Catch::Contains("gateway deadline index x6") &&
                    Catch::Contains("controllers late 23.4ms x1") &&
                    Catch::Contains("largest gap state_written -> state_received 23.4 ms in "
                                    "controllers") &&
                    Catch::Contains("off CPU (nivcsw 3)") &&
                    Catch::Contains("missing: gateway command_received@827"));
}

TEST_CASE("incidents: dumps far apart stay separate incidents, three processes") {
  IncidentLog log;
  const std::uint64_t far = 2000;
  log.add("gateway",
          line("gateway", kSlow, "deadline index", 1, gateway_ticks(kSlow - 5, kSlow + 3)));
  log.add("plant", line("plant", far + 2, "overrun", 1, plant_ticks(far - 5, far + 5)));
  log.add("controllers", line("controllers", far, "late", 2, controller_ticks(far - 5, far + 4)));
  const json r = log.incidents_report();
  REQUIRE(r["incident_count"] == 2);
  CHECK(r["incidents"][0]["tick"] == kSlow);
  CHECK(r["incidents"][0]["dumps"].size() == 1);
  CHECK(r["incidents"][1]["tick"] == far);
  REQUIRE(r["incidents"][1]["dumps"].size() == 2);
  std::set<std::string> nodes;
  for (const auto& e : r["incidents"][1]["timeline"]) nodes.insert(e["node"].get<std::string>());
  CHECK(nodes == std::set<std::string>{"plant", "controllers"});
  // Tick `far`: plant timer_wake at 0 us is the first hop. Without the gateway's hops, the
  // controllers' state_received (200 us) has no state_written: it follows the plant's
  // encoder_written (50 us), the largest gap (150 us; the plant's actuation_received waits
  // 140 us after command_written, the step takes 140 us).
  const json* tw = find_hop(r["incidents"][1]["timeline"], "plant", "timer_wake", far);
  REQUIRE(tw);
  CHECK((*tw)["t_us"] == 0.0);
  const json& v = r["incidents"][1]["verdict"];
  CHECK(v["from"] == json{{"node", "plant"}, {"hop", "encoder_written"}});
  CHECK(v["to"] == json{{"node", "controllers"}, {"hop", "state_received"}});
  CHECK(v["gap_us"].get<double>() == Approx(150));
  CHECK(v["off_cpu"] == false);  // nivcsw 0, step 140 us wall vs 150 us CPU
}

TEST_CASE("incidents: a step far longer than its CPU time is off the CPU, a busy one is not") {
  SECTION("5 ms step wall, 300 us CPU, no involuntary switch: off CPU") {
    IncidentLog log;
    log.add("controllers", line("controllers", kSlow, "late", 1,
                                controller_ticks(kSlow - 3, kSlow + 3, 5000, 0, 300)));
    log.add("gateway",
            line("gateway", kSlow, "deadline index", 1, gateway_ticks(kSlow - 3, kSlow + 3)));
    const json v = log.incidents_report()["incidents"][0]["verdict"];
    CHECK(v["node"] == "controllers");
    CHECK(v["rusage"]["nivcsw"] == 0);
    CHECK(v["step_wall_us"].get<double>() == Approx(5000));
    CHECK(v["step_cpu_us"].get<double>() == Approx(300));
    CHECK(v["off_cpu"] == true);
    CHECK(v["why"] == "step 5000 us wall, 300 us CPU");
  }
  SECTION("5 ms step wall, 4.9 ms CPU: on the CPU (computing)") {
    IncidentLog log;
    log.add("controllers", line("controllers", kSlow, "late", 1,
                                controller_ticks(kSlow - 3, kSlow + 3, 5000, 0, 4900)));
    const json v = log.incidents_report()["incidents"][0]["verdict"];
    CHECK(v["off_cpu"] == false);
    CHECK(v["why"] == "");
  }
}

TEST_CASE("incidents: malformed flight lines are counted and quoted, never fatal") {
  IncidentLog log;
  CHECK(log.add("a", "flight: {not json"));
  CHECK(log.add("a", "flight: [1, 2]"));
  CHECK(log.add("b", "flight: {\"node\":\"b\",\"pid\":1}"));  // no incident, no ticks
  CHECK(log.add("b", "flight: {\"node\":\"b\",\"incident\":{\"tick\":\"x\"},\"ticks\":[]}"));
  CHECK(log.add("c", "[c] warn flight: {\"node\":\"c\",\"incident\":{}}"));  // interleaved
  CHECK_FALSE(log.add("c", "a normal line mentioning flight: recorder"));
  CHECK(log.add("d", "flight: {\"node\":\"d\",\"pid\":1,\"suppressed\":17}"));
  CHECK(log.malformed() == 5);
  CHECK(log.dumps() == 0);
  const json r = log.incidents_report();
  CHECK(r["incident_count"] == 0);
  CHECK(r["flight"]["malformed"] == 5);
  REQUIRE(r["flight"]["malformed_examples"].size() == 3);
  CHECK_THAT(r["flight"]["malformed_examples"][0].get<std::string>(),
             Catch::StartsWith("a: not JSON: flight: {not json"));
  CHECK(r["flight"]["suppressed"]["d"] == 17);
  const std::string s = digitus::launch::format_incidents(
      {{"incidents", json::array({json::object()})}, {"flight", r["flight"]}});
  CHECK_THAT(s, Catch::Contains("5 malformed flight lines") &&
                    Catch::Contains("d: 17 incidents not dumped"));
}

TEST_CASE("incidents: the real FlightRecorder's dumps join as the synthetic ones do") {
  using digitus::node::FlightRecorder;
  using digitus::node::Hop;
  using digitus::node::LogSink;
  std::FILE* gw = std::tmpfile();
  std::FILE* ct = std::tmpfile();
  REQUIRE(gw);
  REQUIRE(ct);
  // The dumps reach the files as a node's reach its log: through a LogSink.
  LogSink gw_log(fileno(gw), 1 << 20, LogSink::WhenFull::kDrop, "test-gw-log");
  LogSink ct_log(fileno(ct), 1 << 20, LogSink::WhenFull::kDrop, "test-ct-log");
  FlightRecorder g("digitus-gateway", 64, 4), c("digitus-finger", 64, 4);
  for (std::uint64_t k = 0; k <= 30; ++k) {
    const double late = k == 20 ? 8000 : 0;  // the controller receives tick 20 8 ms late
    g.mark(k, Hop::kStateWritten, T(k, 100));
    c.mark(k, Hop::kStateReceived, T(k, 200 + late));
    c.mark(k, Hop::kStepStart, T(k, 210 + late));
    c.mark(k, Hop::kStepEnd, T(k, 300 + late));
    c.record_rusage(k, {k == 20 ? 2u : 0u, 1, 0, 0, 80'000}, T(k, 310 + late));
    c.mark(k, Hop::kCommandWritten, T(k, 320 + late));
    if (k != 20) g.mark(k, Hop::kCommandReceived, T(k, 350 + late));
    if (k == 21) g.incident(20, "deadline index", T(k, 0));
    if (k == 20) c.incident(20, "late 8.0ms", T(k, 8200));
    g.poll(k, &gw_log);
    c.poll(k, &ct_log);
  }
  REQUIRE(gw_log.flush());
  REQUIRE(ct_log.flush());
  IncidentLog log;
  for (auto [f, name] : {std::pair{gw, "gateway"}, std::pair{ct, "controllers"}}) {
    std::rewind(f);
    char buf[FlightRecorder::kLineBytes];
    while (std::fgets(buf, sizeof buf, f)) {
      std::string l(buf);
      if (!l.empty() && l.back() == '\n') l.pop_back();
      CHECK(log.add(name, l));
    }
    std::fclose(f);
  }
  CHECK(log.malformed() == 0);
  const json r = log.incidents_report();
  REQUIRE(r["incident_count"] == 1);
  const json& v = r["incidents"][0]["verdict"];
  CHECK(v["tick"] == 20);
  CHECK(v["from"] == json{{"node", "gateway"}, {"hop", "state_written"}});
  CHECK(v["to"] == json{{"node", "controllers"}, {"hop", "state_received"}});
  CHECK(v["gap_us"].get<double>() == Approx(8100));
  CHECK(v["rusage"]["nivcsw"] == 2);
  CHECK(v["off_cpu"] == true);
  CHECK(r["incidents"][0]["missing"] ==
        json::array({{{"tick", 20}, {"node", "gateway"}, {"hop", "command_received"}}}));
}

TEST_CASE("supervisor: flight lines go to the log file and the incident log, not the terminal") {
  const std::string dir = std::string(DIGITUS_BINARY_DIR) + "/tests/launch/scratch-flight";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string dump = line("gw", 5, "deadline index", 1, gateway_ticks(3, 6));
  std::ofstream(dir + "/dump.txt") << dump << "\n";
  auto m = digitus::launch::parse_manifest(R"(
nodes:
  - name: gw
    executable: sh
    args: [-c, "echo before; cat ${DIR}/dump.txt; echo after"]
    bus_args: false
)",
                                           "flight.yaml", {{"DIR", dir}});
  digitus::launch::SupervisorOptions o;
  o.log_dir = dir + "/logs";
  std::vector<std::string> sink;
  std::mutex mu;
  o.sink = [&](const std::string& l) {
    std::lock_guard<std::mutex> lk(mu);
    sink.push_back(l);
  };
  IncidentLog log;
  o.on_line = [&](const std::string& n, const std::string& l) { return log.add(n, l); };
  {
    digitus::launch::Supervisor s(m, o);
    std::atomic<bool> stop{false};
    CHECK(s.run(stop) == 0);
  }
  bool before = false, after = false, flight = false;
  for (const auto& l : sink) {
    before |= l == "[gw] before";
    after |= l == "[gw] after";
    flight |= l.find("flight:") != std::string::npos;
  }
  CHECK(before);
  CHECK(after);
  CHECK_FALSE(flight);
  CHECK(log.dumps() == 1);
  std::ifstream in(dir + "/logs/gw.log");
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains(dump));
}
