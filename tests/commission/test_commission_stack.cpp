// digitus-commission on the live simulated stack (real processes: digitus-commission starts
// digitus-plant and digitus-gateway from deploy/manifests/commission-sim.yaml). Run by
// run_commission.sh inside the DDS isolation frame, which sets DIGITUS_DDS_DOMAIN (one domain
// id per test) and a scratch working directory. Processes are started with posix_spawn and
// stopped by their pid.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/bus/participant.hpp"
#include "digitus/common/csv.hpp"
#include "digitus/controller/carima.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/sim/identify.hpp"

extern char** environ;
using namespace digitus;

namespace {
constexpr int kSamples = 1500;  // per posture: 15 s of simulated time, a few s in lockstep

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

int domain() {
  return std::stoi(env("DIGITUS_DDS_DOMAIN").empty() ? "210" : env("DIGITUS_DDS_DOMAIN"));
}

pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(rc == 0);
  return pid;
}

// Waits for pid; after timeout_s SIGTERM, then SIGKILL. Returns the exit code (-signal).
int wait_for(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGTERM);
      std::this_thread::sleep_for(std::chrono::seconds(3));
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL("pid " << pid << " ran longer than " << timeout_s << " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> commission_args(const std::string& out, int samples,
                                         const std::string& postures) {
  return {
      env("COMMISSION"), std::string(DIGITUS_SOURCE_DIR) + "/deploy/manifests/commission-sim.yaml",
      "--fingers",       "index",
      "--out",           out,
      "--json",          out + "/report.json",
      "--dds",           "cyclonedds",
      "--domain",        std::to_string(domain()),
      "--build-dir",     DIGITUS_BINARY_DIR,
      "--samples",       std::to_string(samples),
      "--postures",      postures,
      "--no-plot",       "--quiet"};
}

sim::IdentifyExperiment offline_experiment(int samples) {
  sim::IdentifyExperiment ex;  // the defaults digitus-commission also has
  ex.samples = samples;
  return ex;
}

std::vector<double> sorted_real_poles(const nlohmann::json& poles) {
  std::vector<double> v;
  for (const auto& p : poles) v.push_back(std::abs(std::complex<double>(p.at(0), p.at(1))));
  std::sort(v.begin(), v.end());
  return v;
}

// IAE of set point vs position from a plant log (t,finger,setpoint,position,...), rows of
// `finger` with a set point, over ticks [0, ticks).
double plant_iae(const std::string& path, const std::string& finger, double ts) {
  const csv::Table t = csv::parse(read_text(path), path);
  const std::size_t cf = t.column("finger"), cw = t.column("setpoint"), cy = t.column("position");
  double iae = 0;
  for (const auto& r : t.rows) {
    if (r.cells.at(cf) != finger || r.cells.at(cw).empty()) continue;
    iae += std::abs(t.number(r, cw) - t.number(r, cy)) * ts;
  }
  return iae;
}
}  // namespace

// The stack the join and model-command tests commission into: lockstep gateway and plant, the
// scripted trajectory, one controller for `fingers` (controller_id 1) at the manifests'
// real-time priorities; the plant (the clock) starts last. stop() ends them by pid.
// FNV-1a 64 of a file's bytes, written out here (not the node's digitus::fnv1a64): the
// expected NodeStatus.model_hash.
std::uint64_t file_fnv1a(const std::string& path) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : read_text(path)) h = (h ^ c) * 1099511628211ULL;
  return h;
}

// The controllers' model as the manifests make it (digitus-sim's seed-ramp design, linear
// plant model) in ./finger-model.json; returns its absolute path.
std::string controllers_model() {
  const std::string path = std::filesystem::absolute("finger-model.json").string();
  REQUIRE(wait_for(spawn({env("SIM"), "--scenario", "seed-ramp", "--controllers", "gpc", "--model",
                          "linear", "--model-out", path},
                         "model.log"),
                   60) == 0);
  return path;
}

struct LockstepStack {
  pid_t gw = -1, fi = -1, tr = -1, pl = -1;
  LockstepStack(const std::string& domain, const std::string& fingers, const std::string& model) {
    gw = spawn({env("GATEWAY"), "--dds", "cyclonedds", "--domain", domain, "--mode", "lockstep",
                "--fingers", fingers, "--rt-policy", "fifo", "--rt-priority", "23"},
               "gw.log");
    fi = spawn({env("FINGER"), "--dds", "cyclonedds", "--domain", domain, "--fingers", fingers,
                "--model", model, "--controller", "gpc_preview", "--lockstep", "--rt-policy",
                "fifo", "--rt-priority", "22"},
               "finger.log");
    tr = spawn({env("TRAJECTORY"), "--dds", "cyclonedds", "--domain", domain, "--script",
                std::string(DIGITUS_SOURCE_DIR) + "/trajectory/config/demo_script.csv"},
               "traj.log");
    std::this_thread::sleep_for(std::chrono::seconds(2));
    pl = spawn({env("PLANT"), "--dds", "cyclonedds", "--domain", domain, "--mode", "lockstep",
                "--ticks", "0", "--initial-deg", "55", "--rt-policy", "fifo", "--rt-priority", "24"},
               "plant.log");
  }
  void stop() {
    for (const pid_t p : {pl, tr, fi, gw}) {
      if (p <= 0) continue;
      kill(p, SIGTERM);
      (void)wait_for(p, 10);
    }
    pl = tr = fi = gw = -1;
  }
};

// An observer of such a stack on its domain: the gateway's status and one node's NodeStatus
// (system/status carries every node's: keep `node`'s).
struct StackWatch {
  bus::Participant participant;
  bus::Reader<bus::GatewayStatus> gateway;
  std::mutex mutex;
  bus::NodeStatus last{};
  bus::Reader<bus::NodeStatus> nodes;
  explicit StackWatch(const std::string& node)
      : participant(config()),
        gateway(participant, listen<bus::GatewayStatus>(bus::TypeId::kGatewayStatus)),
        nodes(participant, node_options(node)) {}
  bus::NodeStatus status() {
    std::lock_guard<std::mutex> lock(mutex);
    return last;
  }
  template <class Pred>
  bool wait_gateway(Pred pred, double s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    bus::GatewayStatus g;
    while (std::chrono::steady_clock::now() < end) {
      if (gateway.latest(g) && pred(g)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

 private:
  static bus::ParticipantConfig config() {
    bus::ParticipantConfig pc;
    pc.vendor = bus::Vendor::kCycloneDds;
    pc.domain_id = domain();
    return pc;
  }
  template <class T>
  static bus::ReaderOptions<T> listen(bus::TypeId t) {
    bus::ReaderOptions<T> o;
    o.qos = bus::listen_qos(t);
    return o;
  }
  bus::ReaderOptions<bus::NodeStatus> node_options(const std::string& node) {
    bus::ReaderOptions<bus::NodeStatus> o = listen<bus::NodeStatus>(bus::TypeId::kNodeStatus);
    o.on_sample = [this, node](const bus::NodeStatus& s) {
      if (s.node.view() != node) return;
      std::lock_guard<std::mutex> lock(mutex);
      last = s;
    };
    return o;
  }
};

TEST_CASE(
    "the commissioned index finger agrees with the offline identification and its seed ramp "
    "on the stack with the offline one",
    "[commission]") {
  if (env("COMMISSION").empty()) {
    WARN("SKIPPED: COMMISSION (digitus-commission) not given: nothing checked");
    return;
  }
  const std::string out = std::filesystem::absolute("out").string();
  const pid_t pid = spawn(commission_args(out, kSamples, "palm_perpendicular,palm_up,palm_down"),
                          "commission.log");
  const int rc = wait_for(pid, 150);
  INFO(read_text("commission.log"));
  REQUIRE(rc == 0);
  const auto report = nlohmann::json::parse(read_text(out + "/report.json"));
  REQUIRE_FALSE(report.at("aborted").get<bool>());
  const auto& idx = report.at("fingers").at("index");
  REQUIRE(idx.at("models").size() == 4);
  const std::string model_file = idx.at("model_file");
  const controller::CarimaModel m = controller::load_model(model_file);
  CHECK(m.integrating);
  CHECK_NOTHROW(m.validate(true));  // increments stable: stable beyond the integrator

  // Offline: the same protocol in one process on the same physics (digitus-sim's identify
  // scenario's code, sim::identify_finger), no bus, no gateway.
  const auto hand = plant_sim::default_hand_params();
  const sim::IdentifyResult off =
      sim::identify_finger(hand.finger(1), offline_experiment(kSamples));
  const nlohmann::json offj = ident::to_json(off.report);
  // Stated tolerance: per method, pole moduli within 0.02, DC gain within 5 %, validation
  // position fit within 2 points; the same method selected. (In lockstep the experiment is
  // the offline one tick for tick, so the agreement is much closer: docs/commissioning.md.)
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& c = idx.at("models").at(i);
    const auto& o = offj.at("models").at(i);
    INFO("method " << c.at("method"));
    REQUIRE(c.at("method") == o.at("method"));
    const auto pc = sorted_real_poles(c.at("poles")), po = sorted_real_poles(o.at("poles"));
    REQUIRE(pc.size() == po.size());
    double dp = 0;
    for (std::size_t j = 0; j < pc.size(); ++j) dp = std::max(dp, std::abs(pc[j] - po[j]));
    CHECK(dp < 0.02);
    std::printf("%-6s |poles| diff %.3g, dc gain %.5g vs %.5g, fit_val_position %.2f vs %.2f %%\n",
                c.at("method").get<std::string>().c_str(), dp, c.at("dc_gain").get<double>(),
                o.at("dc_gain").get<double>(), c.at("fit_val_position").get<double>(),
                o.at("fit_val_position").get<double>());
    CHECK(std::abs(c.at("dc_gain").get<double>() - o.at("dc_gain").get<double>()) <
          0.05 * std::abs(o.at("dc_gain").get<double>()));
    CHECK(std::abs(c.at("fit_val_position").get<double>() -
                   o.at("fit_val_position").get<double>()) < 2.0);
  }
  CHECK(idx.at("selected") == off.report.models.at(off.report.selected).method);
  // The recorded identification log against the offline one: within one encoder count.
  {
    const std::string csvp = out + "/index/palm_perpendicular.csv";
    const csv::Table t = csv::parse(read_text(csvp), csvp);
    const auto& ref = off.logs.at("palm_perpendicular");
    REQUIRE(static_cast<Eigen::Index>(t.rows.size()) == ref.size());
    double dy = 0;
    for (std::size_t k = 0; k < t.rows.size(); ++k)
      dy = std::max(
          dy, std::abs(t.number(t.rows[k], t.column("y")) - ref.y[static_cast<Eigen::Index>(k)]));
    INFO("max |y_commissioned - y_offline| = " << dy << " deg");
    std::printf("palm_perpendicular log: max |y_commissioned - y_offline| = %.3g deg\n", dy);
    CHECK(dy <= 1.44 + 1e-9);
  }

  // The seed ramp on the stack with the commissioned model (plant, gateway, trajectory
  // replaying the reference, finger controller, lockstep) against digitus-sim offline on the
  // same model file: IAE within 10 %.
  if (env("SIM").empty() || env("FINGER").empty() || env("TRAJECTORY").empty()) {
    WARN("SKIPPED: SIM, FINGER or TRAJECTORY not given: the seed-ramp half is not checked");
    return;
  }
  const std::string D = std::to_string(domain());
  REQUIRE(
      wait_for(spawn({env("SIM"), "--scenario", "seed-ramp", "--finger", "index", "--controllers",
                      "gpc_preview", "--gateway-limits", "--model", model_file, "--setpoints-out",
                      "setpoints.csv", "--csv", "offline", "--json", "offline.json"},
                     "sim.log"),
               120) == 0);
  const auto offline = nlohmann::json::parse(read_text("offline.json"));
  const csv::Table ot = csv::parse(read_text("offline/seed-ramp.csv"), "offline/seed-ramp.csv");
  const std::size_t ticks = ot.rows.size();
  double iae_off = 0;
  for (const auto& r : ot.rows)
    iae_off +=
        std::abs(ot.number(r, ot.column("w")) - ot.number(r, ot.column("y_gpc_preview"))) * 0.01;
  const pid_t gw = spawn({env("GATEWAY"), "--dds", "cyclonedds", "--domain", D, "--mode",
                          "lockstep", "--fingers", "index"},
                         "gw.log");
  const pid_t tr = spawn({env("TRAJECTORY"), "--dds", "cyclonedds", "--domain", D, "--setpoints",
                          "setpoints.csv", "--fingers", "index"},
                         "traj.log");
  const pid_t fi = spawn({env("FINGER"), "--dds", "cyclonedds", "--domain", D, "--finger", "index",
                          "--model", model_file, "--controller", "gpc_preview", "--lockstep"},
                         "finger.log");
  std::this_thread::sleep_for(std::chrono::seconds(2));  // discovery before the clock starts
  const pid_t pl =
      spawn({env("PLANT"), "--dds", "cyclonedds", "--domain", D, "--mode", "lockstep", "--ticks",
             std::to_string(ticks), "--initial-deg", "0", "--log", "plant.csv"},
            "plant.log");
  const int prc = wait_for(pl, 90);
  for (const pid_t p : {fi, tr, gw}) {
    kill(p, SIGTERM);
    (void)wait_for(p, 10);
  }
  REQUIRE(prc == 0);
  const double iae_stack = plant_iae("plant.csv", "index", 0.01);
  INFO("seed ramp IAE: offline " << iae_off << ", stack " << iae_stack << " deg s; offline report "
                                 << offline.dump());
  std::printf("seed ramp IAE: offline %.4f, stack %.4f deg s (%+.2f %%)\n", iae_off, iae_stack,
              100.0 * (iae_stack - iae_off) / iae_off);
  REQUIRE(iae_off > 0);
  CHECK(std::abs(iae_stack - iae_off) <= 0.10 * iae_off);
}

TEST_CASE("an e-stop during the experiment aborts it with duty 0 and says so", "[commission]") {
  if (env("COMMISSION").empty()) {
    WARN("SKIPPED: COMMISSION (digitus-commission) not given: nothing checked");
    return;
  }
  const std::string out = std::filesystem::absolute("out").string();
  const pid_t pid = spawn(commission_args(out, 30000, "palm_perpendicular"), "commission.log");
  bus::ParticipantConfig pc;
  pc.vendor = bus::Vendor::kCycloneDds;
  pc.domain_id = domain();
  bus::Participant p(pc);
  bus::ReaderOptions<bus::GatewayStatus> go;
  go.qos = bus::listen_qos(bus::TypeId::kGatewayStatus);
  bus::Reader<bus::GatewayStatus> gw(p, go);
  bus::Writer<bus::EmergencyStop> estop(p);
  // Wait until the gateway shows the index finger ACTIVE under the commissioner.
  bool active = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (!active && std::chrono::steady_clock::now() < end) {
    bus::GatewayStatus s;
    if (gw.latest(s) && s.mode[1] == 1) active = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  INFO(read_text("commission.log"));
  REQUIRE(active);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // well inside the experiment
  bus::EmergencyStop e;
  e.engaged = true;
  (void)e.source.assign("test");
  (void)e.reason.assign("operator pressed the button");
  for (int i = 0; i < 5; ++i) {
    e.seq = static_cast<std::uint64_t>(i + 1);
    REQUIRE(estop.write(e) == bus::WriteStatus::kOk);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int rc = wait_for(pid, 30);
  INFO(read_text("commission.log"));
  CHECK(rc == 1);
  const auto report = nlohmann::json::parse(read_text(out + "/report.json"));
  CHECK(report.at("aborted").get<bool>());
  CHECK(report.at("abort_reason").get<std::string>().find("e-stop engaged by test") !=
        std::string::npos);
  CHECK(report.at("abort_zero_commands").get<int>() >= 1);
  CHECK(report.at("exit_code") == 1);
  // The plant held duty 0 on the index finger from the e-stop on: the log's last rows.
  const std::string plant_csv = out + "/plant-palm_perpendicular.csv";
  const csv::Table t = csv::parse(read_text(plant_csv), plant_csv);
  std::vector<double> duties;
  for (const auto& r : t.rows)
    if (r.cells.at(t.column("finger")) == "index") duties.push_back(t.number(r, t.column("duty")));
  REQUIRE(duties.size() > 10);
  for (std::size_t i = duties.size() - 5; i < duties.size(); ++i) CHECK(duties[i] == 0.0);
  // And it moved before (the experiment ran): some duty was +-20 %.
  CHECK(std::any_of(duties.begin(), duties.end(), [](double d) { return std::abs(d) == 20.0; }));
}

TEST_CASE(
    "joining a running stack the controller stands aside and then reloads the commissioned model",
    "[commission]") {
  if (env("COMMISSION").empty() || env("SIM").empty() || env("FINGER").empty() ||
      env("TRAJECTORY").empty()) {
    WARN("SKIPPED: COMMISSION, SIM, FINGER or TRAJECTORY not given: nothing checked");
    return;
  }
  const std::string D = std::to_string(domain());
  const std::string model_path = controllers_model();
  // The stack: gateway and plant in lockstep, the scripted trajectory, one controller process
  // for index and middle, at the manifests' real-time priorities (a starved gateway takes a
  // live 100 ms-lease writer for dead on this loaded machine: docs/gateway.md "Liveliness").
  // digitus-commission joins it and commissions the index finger only.
  LockstepStack stack(D, "index,middle", model_path);
  const auto stop_all = [&] { stack.stop(); };

  StackWatch watch("finger_index_middle");
  bus::Reader<bus::GatewayStatus>& gws = watch.gateway;
  const auto wait_gateway = [&](auto pred, double s) { return watch.wait_gateway(pred, s); };
  const bool controlled = wait_gateway(
      [](const bus::GatewayStatus& g) { return g.mode[1] == 1 && g.mode[2] == 1; }, 30);
  if (!controlled) stop_all();
  INFO(read_text("gw.log") << read_text("finger.log"));
  REQUIRE(controlled);

  // SAFE transitions before the commissioner joins (a loaded machine can stall the start-up
  // past the command lease: docs/realtime.md); the checks below count those after.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  REQUIRE(wait_gateway([](const bus::GatewayStatus& g) { return g.mode[1] == 1 && g.mode[2] == 1; },
                       20));
  bus::GatewayStatus before{};
  REQUIRE(gws.latest(before));
  auto args =
      commission_args(std::filesystem::absolute("out").string(), 1500, "palm_perpendicular");
  args.push_back("--join");
  // The command lease is 100 ms: on a loaded 2-core machine a SCHED_OTHER participant can miss
  // it and the gateway takes it for dead (SAFE by liveliness). Real time as the manifests run
  // controllers (the finger node below too).
  for (const char* a : {"--rt-policy", "fifo", "--rt-priority", "22"}) args.push_back(a);
  args.push_back("--posture-pause");
  args.push_back("0");
  // Then install the commissioned model on the running controller (controller_id 1) by a
  // system/model command, and wait for its answer (docs/commissioning.md "Install").
  args.push_back("--install");
  const int rc = wait_for(spawn(args, "commission.log"), 120);
  INFO(read_text("commission.log"));
  CHECK(rc == 0);
  const auto report = nlohmann::json::parse(read_text("out/report.json"));
  CHECK_FALSE(report.at("aborted").get<bool>());
  // The controller took the index finger back (through SAFE and recovery), the middle finger
  // stayed under control the whole time: no SAFE transition.
  const bool back = wait_gateway([](const bus::GatewayStatus& g) { return g.mode[1] == 1; }, 20);
  bus::GatewayStatus g{};
  (void)gws.latest(g);
  // The commissioner installed the commissioned model by a bus command: the controller node
  // answered it and runs it (NodeStatus model_hash = the file's FNV-1a).
  const std::string commissioned = report.at("fingers").at("index").at("model_file");
  const std::uint64_t h = file_fnv1a(commissioned);
  const auto& inst = report.at("fingers").at("index").at("install");
  CHECK(inst.at("accepted").get<bool>());
  CHECK(inst.at("running").get<bool>());
  CHECK(inst.at("node") == "finger_index_middle");
  CHECK(inst.at("model_hash").get<std::uint64_t>() == h);
  bool reloaded = false;
  bus::NodeStatus st{};
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (!reloaded && std::chrono::steady_clock::now() < end) {
    st = watch.status();
    reloaded = st.model_hash == h && st.model_reloads >= 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const bool still =
      wait_gateway([](const bus::GatewayStatus& s) { return s.mode[1] == 1 && s.mode[2] == 1; }, 5);
  stop_all();
  INFO(read_text("finger.log"));
  CHECK(back);
  CHECK(g.safe_transitions[2] == before.safe_transitions[2]);  // middle: never SAFE meanwhile
  CHECK(g.safe_transitions[1] > before.safe_transitions[1]);   // index: handed over via SAFE
  CHECK(reloaded);
  CHECK(std::string(st.model_method.view()) == report.at("fingers").at("index").at("selected"));
  CHECK(still);
}

// Freezes the commissioner (SIGSTOP) once it records, past the gateway's lockstep deadline
// (2 s of wall time), until the gateway shows the index finger SAFE, then resumes it (SIGCONT).
// Returns whether the gateway showed SAFE.
bool freeze_until_safe(pid_t pid) {
  bus::ParticipantConfig pc;
  pc.vendor = bus::Vendor::kCycloneDds;
  pc.domain_id = domain();
  bus::Participant p(pc);
  bus::ReaderOptions<bus::GatewayStatus> go;
  go.qos = bus::listen_qos(bus::TypeId::kGatewayStatus);
  bus::Reader<bus::GatewayStatus> gw(p, go);
  const auto mode_becomes = [&](std::uint8_t mode, int seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < end) {
      bus::GatewayStatus s;
      if (gw.latest(s) && s.mode[1] == mode) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  };
  if (!mode_becomes(1, 40)) return false;                // ACTIVE under the commissioner
  std::this_thread::sleep_for(std::chrono::seconds(1));  // recording (after the 0.5 s settle)
  kill(pid, SIGSTOP);
  const bool safe = mode_becomes(2, 10);
  kill(pid, SIGCONT);
  return safe;
}

TEST_CASE("a SAFE transition of the commissioned finger aborts the experiment", "[commission]") {
  if (env("COMMISSION").empty()) {
    WARN("SKIPPED: COMMISSION (digitus-commission) not given: nothing checked");
    return;
  }
  const std::string out = std::filesystem::absolute("out").string();
  // The default (--safe-retries 0): the first SAFE transition during recording aborts.
  const pid_t pid = spawn(commission_args(out, 30000, "palm_perpendicular"), "commission.log");
  const bool safe = freeze_until_safe(pid);
  const int rc = wait_for(pid, 30);
  INFO(read_text("commission.log"));
  REQUIRE(safe);
  CHECK(rc == 1);
  const auto report = nlohmann::json::parse(read_text(out + "/report.json"));
  CHECK(report.at("aborted").get<bool>());
  CHECK(report.at("abort_reason").get<std::string>().find("gateway put index SAFE") !=
        std::string::npos);
  CHECK(report.at("retries").empty());
  CHECK_FALSE(report.at("fingers").at("index").contains("model_file"));  // nothing identified
}

TEST_CASE("a SAFE transition during recording records the posture again", "[commission]") {
  if (env("COMMISSION").empty()) {
    WARN("SKIPPED: COMMISSION (digitus-commission) not given: nothing checked");
    return;
  }
  // --safe-retries 2: the frozen recording is dropped and the posture recorded again from the
  // start; the run completes with every sample of one uninterrupted record.
  const std::string out = std::filesystem::absolute("out").string();
  const int samples = 30000;
  std::vector<std::string> args = commission_args(out, samples, "palm_perpendicular");
  args.insert(args.end(), {"--safe-retries", "2"});
  const pid_t pid = spawn(args, "commission.log");
  const bool safe = freeze_until_safe(pid);
  const int rc = wait_for(pid, 90);
  const std::string log = read_text("commission.log");
  INFO(log);
  REQUIRE(safe);
  REQUIRE(rc == 0);
  const auto report = nlohmann::json::parse(read_text(out + "/report.json"));
  CHECK_FALSE(report.at("aborted").get<bool>());
  REQUIRE(report.at("retries").size() == 1);
  const auto& r = report.at("retries").at(0);
  CHECK(r.at("finger") == "index");
  CHECK(r.at("posture") == "palm_perpendicular");
  CHECK(r.at("reason").get<std::string>().find("recording again (retry 1 of 2)") !=
        std::string::npos);
  CHECK(log.find("recording again (retry 1 of 2)") != std::string::npos);
  const auto& idx = report.at("fingers").at("index");
  CHECK(idx.at("logs").at("palm_perpendicular").at("samples") == samples);
  CHECK(idx.at("logs").at("palm_perpendicular").at("gaps") == 0);  // lockstep: none missed
  CHECK(idx.contains("model_file"));
}

TEST_CASE("a bus command reloads a good model bumplessly and refuses an unstable one",
          "[commission]") {
  if (env("SIM").empty() || env("FINGER").empty() || env("TRAJECTORY").empty()) {
    WARN("SKIPPED: SIM, FINGER or TRAJECTORY not given: nothing checked");
    return;
  }
  const std::string D = std::to_string(domain());
  const std::string model_path = controllers_model();
  // Two other model files: a good one (another stable first-order lag, method "test-b") and
  // one unstable beyond the integrator (the increments' pole at 1.05).
  const controller::CarimaModel running = controller::load_model(model_path);
  controller::CarimaModel good = controller::zoh_integrator_lag(2.5, 0.04, running.ts);
  good.source = {{"method", "test-b"}};
  controller::CarimaModel bad = running;
  bad.a = controller::Poly(2);
  bad.a << 1.0, -1.05;
  const std::string good_path = std::filesystem::absolute("good-model.json").string();
  const std::string bad_path = std::filesystem::absolute("unstable-model.json").string();
  controller::save_model(good, good_path);
  controller::save_model(bad, bad_path);
  const std::uint64_t h_running = file_fnv1a(model_path), h_good = file_fnv1a(good_path);

  // The stack of the join test: lockstep gateway and plant, the scripted trajectory, one
  // controller for the index finger (node finger_index, controller_id 1), at real-time
  // priorities.
  LockstepStack stack(D, "index", model_path);
  const auto stop_all = [&] { stack.stop(); };

  StackWatch watch("finger_index");
  bus::Participant& p = watch.participant;
  bus::Reader<bus::GatewayStatus>& gws = watch.gateway;
  bus::ReaderOptions<bus::MotorCommand> co;
  co.qos = bus::listen_qos(bus::TypeId::kMotorCommand);
  co.queue_depth = 1 << 16;  // lockstep runs faster than real time: keep every command
  bus::Reader<bus::MotorCommand> commands(p, co);
  bus::Writer<bus::ModelCommand> sender(p);
  const auto status = [&] { return watch.status(); };
  const auto wait_gateway = [&](auto pred, double s) { return watch.wait_gateway(pred, s); };
  const bool controlled =
      wait_gateway([](const bus::GatewayStatus& g) { return g.mode[1] == 1; }, 30);
  if (!controlled) stop_all();
  INFO(read_text("gw.log") << read_text("finger.log"));
  REQUIRE(controlled);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  bus::GatewayStatus before{};
  REQUIRE(gws.latest(before));
  // Sends a request until the node's NodeStatus answers it (or 10 s), then waits `extra_s` for
  // the model the answer implies.
  const auto ask = [&](std::uint64_t id, const std::string& path, std::uint64_t want_hash) {
    bus::ModelCommand c;
    c.request_id = id;
    c.controller_id = 1;  // digitus-finger's default; node empty: by controller id
    REQUIRE(c.model_path.assign(path));
    REQUIRE(c.source.assign("test_commission_stack"));
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    auto next = std::chrono::steady_clock::now();
    bus::NodeStatus s{};
    while (std::chrono::steady_clock::now() < end) {
      s = status();
      if (s.command_request_id == id && s.model_hash == want_hash) break;
      if (s.command_request_id != id && std::chrono::steady_clock::now() >= next) {
        c.seq += 1;
        REQUIRE(sender.write(c) == bus::WriteStatus::kOk);
        next = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return s;
  };
  bus::MotorCommand c;
  while (commands.take(c)) {
  }
  const bus::NodeStatus accepted = ask(7001, good_path, h_good);
  std::this_thread::sleep_for(std::chrono::seconds(1));  // the new law runs a while
  std::vector<bus::MotorCommand> cmds;
  while (commands.take(c))
    if (c.finger == 1 && c.controller_id == 1) cmds.push_back(c);
  const bus::NodeStatus refused = ask(7002, bad_path, h_good);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  bus::GatewayStatus after{};
  const bool still = wait_gateway([](const bus::GatewayStatus& g) { return g.mode[1] == 1; }, 5);
  (void)gws.latest(after);
  stop_all();
  INFO(read_text("finger.log"));
  CHECK(h_running != h_good);
  // Accepted: the answer, then the new model in NodeStatus.
  CHECK(accepted.command_request_id == 7001);
  CHECK(accepted.command_result == bus::NodeStatus::kCommandAccepted);
  CHECK(accepted.model_hash == h_good);
  CHECK(std::string(accepted.model_method.view()) == "test-b");
  // Bumpless on the stack: the controller kept commanding on consecutive ticks across the
  // swap (a restart through a hold leaves ticks out), its status never showed a hold once
  // running, and the finger never went SAFE (the gateway's own count). The exact bumpless
  // step (the new law's first command from (y, applied duty)) is test_commission_reload's.
  // (finger/command is best effort: up to 2 samples lost on the way to this reader are
  // allowed. Duty 0 is no sign of a hold here: at rest after the script GPC commands 0.)
  REQUIRE(cmds.size() > 50);
  std::uint64_t gaps = 0;
  for (std::size_t i = 1; i < cmds.size(); ++i)
    if (cmds[i].tick != cmds[i - 1].tick + 1) ++gaps;
  CHECK(gaps <= 2);
  const std::string flog = read_text("finger.log");
  const auto running_at = flog.find("index: running");
  REQUIRE(running_at != std::string::npos);
  CHECK(flog.find("index: hold", running_at) == std::string::npos);
  // Refused: the reason, and the good model keeps running.
  CHECK(refused.command_request_id == 7002);
  CHECK(refused.command_result == bus::NodeStatus::kCommandRefused);
  CHECK(std::string(refused.command_reason.view()).find("unstable beyond the integrator") !=
        std::string::npos);
  CHECK(refused.model_hash == h_good);
  CHECK(still);
  CHECK(after.safe_transitions[1] == before.safe_transitions[1]);
}

TEST_CASE("the emulated Ability Hand's index finger is commissioned through the stack",
          "[commission]") {
  if (env("COMMISSION").empty() || env("GATEWAY").empty() || env("EMULATOR").empty()) {
    WARN("SKIPPED: COMMISSION, GATEWAY or EMULATOR not given: nothing checked");
    return;
  }
  // deploy/manifests/ability-hand-emulated.yaml's hand side: digitus-hand-emulator on a pty
  // (FIFO 26) and the gateway with the ability-hand backend (FIFO 24, wall clock, the pty's
  // link budget), the commissioner at the controllers' FIFO 22. One posture (the emulator's
  // hand file is fixed): identified on the first 2/3, validated on the rest.
  const std::string out = std::filesystem::absolute("out").string();
  const int samples = 1000;  // 10 s of wall clock
  std::vector<std::string> args = {
      env("COMMISSION"),
      std::string(DIGITUS_SOURCE_DIR) + "/deploy/manifests/ability-hand-emulated.yaml",
      "--fingers",
      "index",
      "--out",
      out,
      "--json",
      out + "/report.json",
      "--dds",
      "cyclonedds",
      "--domain",
      std::to_string(domain()),
      "--build-dir",
      DIGITUS_BINARY_DIR,
      "--samples",
      std::to_string(samples),
      "--postures",
      "palm_perpendicular",
      "--rt-policy",
      "fifo",
      "--rt-priority",
      "22",
      "--no-plot",
      "--quiet",
      // A SAFE transition during the recording (a deadline this shared 2-core machine misses
      // about once in 12 runs) records the posture again instead of aborting the run
      // (docs/commissioning.md "Safety"); what is checked below is the completed record.
      "--safe-retries",
      "2"};
  const int rc = wait_for(spawn(args, "commission.log"), 80);
  INFO(read_text("commission.log") << read_text(out + "/logs/palm_perpendicular/gateway.log"));
  REQUIRE(rc == 0);
  const auto report = nlohmann::json::parse(read_text(out + "/report.json"));
  REQUIRE_FALSE(report.at("aborted").get<bool>());
  // A SAFE transition during recording (a deadline this shared machine missed) is recorded
  // again (docs/commissioning.md "Safety"): shown, and the record is still complete.
  std::printf("recordings started again after a SAFE transition: %zu\n",
              report.at("retries").size());
  for (const auto& r : report.at("retries")) std::printf("  %s\n", r.at("reason").dump().c_str());
  const auto& idx = report.at("fingers").at("index");
  CHECK(idx.at("logs").at("palm_perpendicular").at("samples") == samples);
  // Wall clock: a tick the commissioner did not see is repeated and interpolated; at most 1 %.
  CHECK(idx.at("logs").at("palm_perpendicular").at("gaps").get<int>() <= samples / 100);
  const controller::CarimaModel m = controller::load_model(idx.at("model_file"));
  CHECK(m.integrating);
  CHECK_NOTHROW(m.validate(true));

  // Expectation: digitus-sim's identify scenario on the same physics (the emulator simulates
  // plant_sim's hand with ability_hand_params(), plant_sim/config/hand_ability.yaml). Stated
  // tolerance: per method, the DC gain (deg per tick per % duty) within 30 %. Not closer: the
  // hand's link adds one tick of transport delay (docs/hardware.md "Timing"), which the
  // na = 2, nb = 2, nk = 1 structure does not hold and which biases every estimate; the
  // experiment is one posture of 1000 wall-clock samples against three of 3000 offline.
  // Measured in one run (docs/commissioning.md): +9 % .. +25 %.
  const auto hand = plant_sim::ability_hand_params();
  const sim::IdentifyResult off = sim::identify_finger(hand.finger(1), offline_experiment(3000));
  const nlohmann::json offj = ident::to_json(off.report);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& c = idx.at("models").at(i);
    const auto& o = offj.at("models").at(i);
    REQUIRE(c.at("method") == o.at("method"));
    const double gc = c.at("dc_gain").get<double>(), go = o.at("dc_gain").get<double>();
    std::printf("%-6s dc gain %.5g vs offline %.5g (%+.1f %%), fit_val_position %.2f vs %.2f %%\n",
                c.at("method").get<std::string>().c_str(), gc, go, 100.0 * (gc - go) / go,
                c.at("fit_val_position").get<double>(), o.at("fit_val_position").get<double>());
    INFO("method " << c.at("method"));
    CHECK(std::abs(gc - go) <= 0.30 * std::abs(go));
  }
}
