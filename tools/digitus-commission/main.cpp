// digitus-commission MANIFEST --fingers index,middle|all --out DIR --json REPORT: the paper's
// identification experiment (sections 3.2, 4.1) on the live stack, through the gateway and
// under its rules; one model file per finger (docs/commissioning.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>

#include "digitus/bus/participant.hpp"
#include "digitus/commission/bus_run.hpp"
#include "digitus/commission/experiment.hpp"
#include "digitus/commission/hand_side.hpp"
#include "digitus/commission/install.hpp"
#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/common/fingers.hpp"
#include "digitus/controller/carima.hpp"
#include "digitus/launch/manifest.hpp"
#include "digitus/launch/supervisor.hpp"
#include "digitus/node/realtime.hpp"
#include "digitus/plant_sim/params.hpp"
#include "plot.hpp"  // tools/digitus-ident: the identification figures

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text)) throw digitus::FileError("cannot write " + path);
}
}  // namespace

int main(int argc, char** argv) {
  using namespace digitus;
  namespace fs = std::filesystem;
  CLI::App app(
      "digitus-commission: PRBS identification of the chosen fingers through the gateway, one "
      "model file per finger (docs/commissioning.md)");
  std::string manifest_path, fingers_arg, out_dir, report_path, dds, hand_path, postures_arg;
  std::string build_dir = DIGITUS_COMMISSION_BUILD_DIR;
  int domain = -1;
  bool join = false, no_plot = false, quiet = false;
  double posture_pause = 5.0, initial_deg = 55.0;
  unsigned controller_id = 0xC0;
  std::vector<std::string> sets;
  commission::ExperimentOptions ex;
  app.add_option("manifest", manifest_path,
                 "deploy manifest whose hand side (plant/hand backend, gateway) is started, or "
                 "whose bus settings are used with --join")
      ->required();
  app.add_option("--fingers", fingers_arg, "fingers to commission: a,b | all")->required();
  app.add_option("--out", out_dir, "output directory (logs, models, tables, plots)")->required();
  app.add_option("--json", report_path, "REPORT file (JSON)")->required();
  app.add_flag("--join", join, "join a running stack instead of starting the hand side");
  app.add_option("--build-dir", build_dir, "${BUILD_DIR} of the manifest (default: this build)");
  app.add_option("--dds", dds, "vendor (fastdds | cyclonedds; default: the manifest's)");
  app.add_option("--domain", domain, "DDS domain id, 0..232 (default: the manifest's)")
      ->check(CLI::Range(0, 232));
  app.add_option("--set", sets, "manifest variable NAME=VALUE (repeatable)");
  app.add_option("--postures", postures_arg,
                 "postures in order: identify on the first, validate on the second (default "
                 "palm_perpendicular,palm_up,palm_down)");
  app.add_option("--amplitude", ex.amplitude_pct, "PRBS amplitude, % duty")->capture_default_str();
  app.add_option("--clock-period", ex.clock_period, "samples per PRBS bit")->capture_default_str();
  app.add_option("--register-length", ex.register_length, "PRBS register length")
      ->capture_default_str();
  app.add_option("--prbs-seed", ex.seed, "PRBS register start state")->capture_default_str();
  app.add_option("--samples", ex.samples, "samples per posture")->capture_default_str();
  app.add_option("--guard-low", ex.guard_low_deg, "below this angle a closing excitation only, deg")
      ->capture_default_str();
  app.add_option("--guard-high", ex.guard_high_deg, "above this an opening excitation only, deg")
      ->capture_default_str();
  app.add_option("--split", ex.split, "one posture: identification fraction")
      ->capture_default_str();
  app.add_option("--lowpass", ex.lowpass_hz, "low-pass before estimation, Hz")
      ->capture_default_str();
  app.add_option("--ts", ex.ts, "sample time of the stack, s")->capture_default_str();
  app.add_option("--hand", hand_path,
                 "plant_sim hand file of the simulated hand (default: built-in)");
  app.add_option("--initial-deg", initial_deg, "start angle of the simulated fingers, deg")
      ->capture_default_str();
  app.add_option("--controller-id", controller_id, "MotorCommand.controller_id of the commissioner")
      ->capture_default_str();
  app.add_option("--posture-pause", posture_pause,
                 "--join: seconds between postures for the operator to turn the hand")
      ->capture_default_str();
  std::string rt_policy = "inherit";
  int rt_priority = 0;
  app.add_option("--rt-policy", rt_policy,
                 "scheduling of the commissioner (inherit | other | fifo | rr): in wall mode it "
                 "answers every tick like a controller (docs/realtime.md)")
      ->capture_default_str();
  app.add_option("--rt-priority", rt_priority, "priority for fifo/rr, 1..99")
      ->capture_default_str();
  double settle = 0.5;
  app.add_option(
         "--settle", settle,
         "stack time (s of ticks) the finger must be ACTIVE under the commissioner (at duty 0) "
         "before recording")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  int safe_retries = 0;
  app.add_option("--safe-retries", safe_retries,
                 "SAFE transitions of a finger during a posture's recording that start its "
                 "recording again (the samples so far dropped); one more aborts. 0: the first "
                 "SAFE aborts")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  bool install = false;
  std::string install_node;
  unsigned install_controller_id = 1;
  double install_timeout = 10.0;
  app.add_flag("--install", install,
               "with --join: after commissioning, ask the finger's controller over the bus "
               "(system/model) to reload the commissioned model and wait for its answer");
  app.add_option("--install-node", install_node,
                 "--install: the controller node (its NodeStatus name, e.g. finger_index); "
                 "default: by --install-controller-id");
  app.add_option("--install-controller-id", install_controller_id,
                 "--install: the controller_id of the finger's controller (digitus-finger's "
                 "default 1)")
      ->capture_default_str();
  app.add_option("--install-timeout", install_timeout, "--install: seconds to wait for the answer")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  app.add_flag("--no-plot", no_plot, "no PNG figures");
  app.add_flag("--quiet", quiet, "node output to the log files only");
  if (const int rc = parse_command_line(app, argc, argv, "digitus-commission"); rc >= 0) return rc;

  return run_main("digitus-commission", [&]() -> int {
    const std::vector<std::size_t> fingers = commission::parse_fingers(fingers_arg);
    if (install && !join)
      throw ConfigError("--install needs --join (a running controller to install the model on)");
    if (install && install_controller_id == 0 && install_node.empty())
      throw ConfigError("--install-controller-id 0: no node has it; give 1.. or --install-node");
    if (!postures_arg.empty()) ex.postures = commission::parse_postures(postures_arg);
    ex.validate();
    const plant_sim::HandParams hand_base = hand_path.empty()
                                                ? plant_sim::default_hand_params()
                                                : plant_sim::load_hand_params(hand_path);
    fs::create_directories(out_dir);
    const fs::path out = fs::absolute(out_dir);

    launch::Variables vars{{"MANIFEST_DIR", fs::absolute(manifest_path).parent_path().string()},
                           {"SOURCE_DIR", DIGITUS_COMMISSION_SOURCE_DIR},
                           {"BUILD_DIR", build_dir},
                           {"OUT_DIR", out.string()}};
    for (const auto& kv : sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ConfigError("--set '" + kv + "': wanted NAME=VALUE");
      vars[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    std::string finger_list;
    for (const auto f : fingers)
      finger_list += (finger_list.empty() ? "" : ",") + std::string(finger_name(f));
    // The hand-side variables a commissioning manifest uses (deploy/manifests/commission-sim.yaml).
    vars["FINGERS"] = finger_list;
    vars["TS"] = std::to_string(ex.ts);
    vars["INITIAL_DEG"] = std::to_string(initial_deg);
    // No tick limit: the take-over's length is not known beforehand (it waits for the
    // gateway's status); the run is stopped when the experiment is done.
    vars["TICKS"] = "0";
    vars["POSTURE"] = ex.postures.front();
    vars["HAND_FILE"] = (out / ("hand-" + ex.postures.front() + ".yaml")).string();
    const launch::Manifest probe = launch::load_manifest(manifest_path, vars);  // checks it early

    bus::ParticipantConfig pc;
    pc.name = "digitus-commission";
    pc.apply_environment();
    const std::string vendor = !dds.empty() ? dds : probe.dds;
    if (!vendor.empty()) pc.vendor = bus::parse_vendor(vendor);
    const int d = domain >= 0 ? domain : probe.domain;
    if (d >= 0) pc.domain_id = d;
    pc.sample_time_s = ex.ts;
    pc.validate();
    // Real time before the participant exists, so its threads get it too (the hand side's
    // children are reset to normal scheduling by the Supervisor).
    node::RealtimeConfig rt;
    rt.policy = node::parse_sched_policy(rt_policy, "--rt-policy");
    rt.priority = rt_priority;
    rt.validate("--rt-policy/--rt-priority");
    if (const std::string line = node::apply_realtime(rt); !line.empty())
      std::cout << "[commission] " << line << "\n";
    bus::Participant participant(pc);

    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    commission::BusRunOptions ro;
    ro.controller_id = controller_id;
    ro.expect_takeover = join;
    ro.settle_s = settle;
    ro.safe_retries = safe_retries;
    std::string current_posture;
    ro.on_retry = [&](std::size_t, const std::string& why) {
      std::cout << "[commission] " << current_posture << ": " << why << std::endl;
    };
    std::map<std::size_t, std::map<std::string, ident::Dataset>> logs;
    nlohmann::json report = {{"fingers", nlohmann::json::object()},
                             {"manifest", manifest_path},
                             {"started_at", utc_now()},
                             {"mode", join ? "join" : "started"},
                             {"aborted", false},
                             {"retries", nlohmann::json::array()}};
    for (const auto& posture : ex.postures) {
      current_posture = posture;
      std::optional<commission::HandSide> hand;
      if (!join) {
        plant_sim::HandParams hp = hand_base;
        hp.posture = plant_sim::parse_posture(posture);
        const std::string hand_file = (out / ("hand-" + posture + ".yaml")).string();
        write_text(hand_file, plant_sim::to_yaml(hp));
        vars["POSTURE"] = posture;
        vars["HAND_FILE"] = hand_file;
        launch::SupervisorOptions so;
        so.dds = dds;
        so.domain = domain;
        so.log_dir = (out / "logs" / posture).string();
        if (quiet) so.sink = [](const std::string&) {};
        launch::Manifest side = commission::hand_side(launch::load_manifest(manifest_path, vars));
        // The posture reaches a simulated hand only through ${HAND_FILE}; a manifest that does
        // not use it keeps its hand's own posture: said, and in REPORT.
        bool uses_hand_file = false;
        for (const auto& n : side.nodes)
          for (const auto& a : n.args) uses_hand_file = uses_hand_file || a == hand_file;
        report["postures_applied"] = uses_hand_file;
        if (!uses_hand_file)
          std::cout << "[commission] note: the manifest's hand side does not use ${HAND_FILE}: "
                    << "the hand keeps its own posture, '" << posture << "' is a label only\n";
        hand.emplace(std::move(side), so);
        std::cout << "[commission] " << posture << ": started the hand side (" << hand->node_names()
                  << ")\n";
      } else {
        std::cout << "[commission] " << posture << ": turn the hand to " << posture
                  << "; starting in " << posture_pause << " s\n"
                  << std::flush;
        std::this_thread::sleep_for(std::chrono::duration<double>(posture_pause));
      }
      std::atomic<bool> stop{false};
      std::thread watch([&] {  // the run stops on a signal or when the hand side ended
        while (!stop.load()) {
          if (g_stop.load() || (hand && hand->ended())) stop.store(true);
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
      commission::PostureRun run;
      try {
        run = commission::run_posture(participant, fingers, ex, posture, ro, stop);
      } catch (...) {
        stop.store(true);
        watch.join();
        throw;
      }
      const bool interrupted = stop.load() && !run.aborted;
      stop.store(true);
      watch.join();
      // After an abort the hand side runs on a moment, so that the plant's log shows the
      // finger held at duty 0 by the gateway (SAFE / e-stop) before everything stops.
      if (hand && run.aborted) std::this_thread::sleep_for(std::chrono::milliseconds(500));
      if (hand) hand->stop();
      for (const auto& [f, why] : run.retries) {
        report["retries"].push_back(
            {{"posture", posture}, {"finger", std::string(finger_name(f))}, {"reason", why}});
      }
      for (const auto& [f, log] : run.logs) {
        const fs::path dir = out / std::string(finger_name(f));
        fs::create_directories(dir);
        const std::string csv_path = (dir / (posture + ".csv")).string();
        if (log.size() > 0) ident::write_csv(log, csv_path);
        logs[f][posture] = log;
        report["fingers"][std::string(finger_name(f))]["logs"][posture] = {
            {"csv", csv_path}, {"samples", log.size()}, {"gaps", run.gaps.at(f)}};
      }
      if (run.aborted || interrupted) {
        report["aborted"] = true;
        report["abort_reason"] = run.aborted
                                     ? run.abort_reason
                                     : (g_stop.load() ? std::string("interrupted (signal)")
                                                      : std::string("the hand side stopped"));
        report["abort_posture"] = posture;
        report["abort_zero_commands"] = run.zero_commands;
        std::cout << "[commission] ABORTED in " << posture << ": "
                  << report["abort_reason"].get<std::string>() << " (duty 0 sent)\n";
        break;
      }
      std::cout << "[commission] " << posture << ": recorded " << ex.samples
                << " samples per finger\n";
    }
    report["experiment"] = {{"ts", ex.ts},
                            {"amplitude_pct", ex.amplitude_pct},
                            {"clock_period", ex.clock_period},
                            {"register_length", ex.register_length},
                            {"samples", ex.samples},
                            {"guard_deg", {ex.guard_low_deg, ex.guard_high_deg}},
                            {"postures", ex.postures},
                            {"lowpass_hz", ex.lowpass_hz}};
    int rc = kExitOk;
    if (report["aborted"].get<bool>()) {
      rc = kExitRunTime;
    } else {
      for (const auto f : fingers) {
        const std::string name(finger_name(f));
        const fs::path dir = out / name;
        const ident::Report r = commission::identify_logs(logs.at(f), ex);
        controller::CarimaModel model = r.model();
        model.source["commissioned"] = {
            {"finger", name},
            {"date", utc_now()},
            {"experiment", report["experiment"]},
            {"identification", ex.postures[0]},
            {"validation", ex.postures.size() > 1 ? ex.postures[1] : "split"}};
        const std::string model_file = (dir / "model.json").string();
        controller::save_model(model, model_file);
        const std::string table = ident::table(r);
        write_text((dir / "table.txt").string(), table);
        write_text((dir / "ident.json").string(), ident::to_json(r).dump(2) + "\n");
        nlohmann::json fr = commission::finger_report(r, model_file);
        fr["logs"] = report["fingers"][name]["logs"];
        fr["table_file"] = (dir / "table.txt").string();
        if (!no_plot) {
          tools::plot_report(r, (dir / "plots").string());
          fr["plots"] = {(dir / "plots" / "validation.png").string(),
                         (dir / "plots" / "residuals.png").string()};
        }
        report["fingers"][name] = fr;
        std::cout << "\n"
                  << name << ": identified on " << r.id_name << ", validated on " << r.val_name
                  << " (Table 1 layout)\n"
                  << table << name << ": selected " << fr["selected"].get<std::string>() << " -> "
                  << model_file << "\n";
      }
    }
    if (install && rc == kExitOk) {
      // One request per finger, in order (one model per controller node: docs/finger-node.md).
      std::uint64_t request_id =
          static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
      for (const auto f : fingers) {
        const std::string name(finger_name(f));
        commission::InstallRequest req;
        req.model_path = fs::absolute(report["fingers"][name]["model_file"].get<std::string>());
        req.node = install_node;
        req.controller_id = install_controller_id;
        req.request_id = ++request_id;
        req.timeout_s = install_timeout;
        const commission::InstallResult ir = commission::install_model(participant, req, g_stop);
        report["fingers"][name]["install"] = {
            {"request_id", req.request_id}, {"node", ir.node},     {"accepted", ir.accepted},
            {"running", ir.running},        {"reason", ir.reason}, {"model_hash", ir.hash},
            {"seconds", ir.seconds}};
        std::cout << "[commission] install " << name << " -> "
                  << (ir.node.empty() ? std::string("?") : ir.node) << ": "
                  << (ir.running    ? "running"
                      : ir.accepted ? "accepted, not running"
                                    : "FAILED")
                  << " (" << ir.reason << ", " << ir.seconds << " s)\n";
        if (!ir.running) rc = kExitRunTime;
      }
    }
    report["exit_code"] = rc;
    const fs::path rp(report_path);
    if (rp.has_parent_path()) fs::create_directories(rp.parent_path());
    write_text(report_path, report.dump(2) + "\n");
    std::cout << "[commission] report written to " << report_path << "\n";
    return rc;
  });
}
