// digitus-launch MANIFEST.yaml [--dds V] [--domain N] [--duration S] [--report FILE]: starts,
// supervises and stops the processes of a deploy manifest, monitors the bus and writes the
// run report (docs/launch.md).
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "board_cli.hpp"
#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/launch/incidents.hpp"
#include "digitus/launch/manifest.hpp"
#include "digitus/launch/monitor.hpp"
#include "digitus/launch/plant_log.hpp"
#include "digitus/launch/stall_watch.hpp"
#include "digitus/launch/supervisor.hpp"
#include "digitus/node/runtime.hpp"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "digitus-launch: start, supervise and stop the nodes of a deploy manifest, "
      "monitor the bus, write the run report (docs/launch.md)");
  std::string manifest_path, dds, report_path, plot_dir, plant_csv, log_dir, monitor_dds;
  std::string build_dir = DIGITUS_LAUNCH_BUILD_DIR, out_dir = "out";
  int domain = -1;
  double duration = -1, grace = -1;
  bool no_monitor = false, dry_run = false, quiet = false, no_stall_watch = false;
  std::vector<std::string> sets;
  app.add_option("manifest", manifest_path, "deploy manifest (deploy/manifests/*.yaml)")
      ->required();
  app.add_option("--dds", dds,
                 "vendor passed to every node without its own (fastdds | cyclonedds)");
  app.add_option("--domain", domain, "DDS domain id passed to every node, 0..232")
      ->check(CLI::Range(0, 232));
  app.add_option("--duration", duration, "stop everything after S seconds (0 = run until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--grace", grace, "SIGTERM -> SIGKILL grace period, s")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--report", report_path, "write the JSON run report here");
  app.add_option("--plot", plot_dir, "write set point/position/duty PNGs per finger here");
  app.add_option("--plant-csv", plant_csv, "plant log for energy and plots (default: manifest's)");
  app.add_option("--log-dir", log_dir, "per-node log files (default: manifest's, 'logs')");
  app.add_option("--out-dir", out_dir, "${OUT_DIR} of the manifest (default: out)");
  app.add_option("--build-dir", build_dir, "${BUILD_DIR} of the manifest (default: this build)");
  app.add_option("--monitor-dds", monitor_dds,
                 "vendor of the monitor (default: --dds or manifest's)");
  app.add_option("--set", sets, "manifest variable NAME=VALUE (repeatable), e.g. --set TS=0.001");
  app.add_flag("--no-monitor", no_monitor, "do not join the bus (no report metrics)");
  std::string critical = "all";
  app.add_option("--critical-fingers", critical,
                 "fingers that must become ACTIVE and not end SAFE, else exit 1: a,b | all (every "
                 "finger with states) | none")
      ->capture_default_str();
  app.add_flag("--no-stall-watch", no_stall_watch,
               "do not watch for machine stalls (a SCHED_FIFO 99 thread per CPU waking every "
               "min(1 ms, Ts/2); docs/realtime.md)");
  app.add_flag("--dry-run", dry_run, "print the command lines in start order and exit");
  app.add_flag("--quiet", quiet, "do not echo node output (log files only)");
  digitus::launch::BoardCli board_cli;  // --board/--emit/--install (board_cli.hpp)
  digitus::launch::add_board_options(app, board_cli);
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-launch"); rc >= 0) return rc;
  try {
    digitus::launch::check_board_options(board_cli);
    // A board's ${OUT_DIR} is its state folder unless --out-dir says otherwise.
    if (board_cli.active() && app.count("--out-dir") == 0) out_dir = board_cli.paths.state_dir;
    namespace fs = std::filesystem;
    const fs::path mp = fs::absolute(manifest_path);
    digitus::launch::Variables vars{{"MANIFEST_DIR", mp.parent_path().string()},
                                    {"SOURCE_DIR", DIGITUS_LAUNCH_SOURCE_DIR},
                                    {"BUILD_DIR", build_dir},
                                    {"OUT_DIR", out_dir}};
    for (const auto& kv : sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw digitus::ConfigError("--set '" + kv + "': wanted NAME=VALUE");
      }
      vars[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    digitus::launch::Manifest manifest = digitus::launch::load_manifest(manifest_path, vars);
    if (board_cli.active()) {
      if (domain >= 0) manifest.domain = domain;  // --domain: the board's DIGITUS_DDS_DOMAIN
      return digitus::launch::run_board(manifest, board_cli, argv[0]);
    }
    if (plant_csv.empty()) plant_csv = manifest.plant_csv;
    std::optional<digitus::bus::Participant> participant;
    std::optional<digitus::launch::Monitor> monitor;
    // Flight recorder dumps ("flight: {...}") are joined into incidents for the report; they
    // stay in the node logs but are not echoed (one line can be tens of KB).
    digitus::launch::IncidentOptions io;
    io.ts = manifest.ts;
    digitus::launch::IncidentLog incidents(io);
    digitus::launch::SupervisorOptions so;
    so.on_stopping = [&monitor, &incidents] {  // the report covers the run, not the shutdown
      if (monitor) monitor->freeze();
      incidents.set_run_end_ns(digitus::node::now_ns());
    };
    so.on_line = [&incidents](const std::string& name, const std::string& line) {
      return incidents.add(name, line);
    };
    so.dds = dds;
    so.domain = domain;
    so.duration_s = duration;
    so.grace_s = grace;
    so.log_dir = log_dir;
    if (quiet)
      so.sink = [](const std::string& l) {
        if (l.rfind("[launch]", 0) == 0) std::cout << l << '\n' << std::flush;
      };
    digitus::launch::Supervisor sup(manifest, so);
    if (dry_run) {
      for (const auto& n : manifest.nodes) {
        std::cout << n.name << ":";
        for (const auto& a : sup.command_line(n)) std::cout << ' ' << a;
        std::cout << '\n';
      }
      return 0;
    }
    fs::create_directories(out_dir);
    if (!no_monitor) {
      digitus::bus::ParticipantConfig pc;
      pc.name = "digitus-launch";
      pc.apply_environment();
      const std::string v = !monitor_dds.empty() ? monitor_dds : !dds.empty() ? dds : manifest.dds;
      if (!v.empty()) pc.vendor = digitus::bus::parse_vendor(v);
      const int d = domain >= 0 ? domain : manifest.domain;
      if (d >= 0) pc.domain_id = d;
      if (manifest.security.enabled) pc.security = manifest.security.dir + "/monitor";
      pc.validate();
      participant.emplace(pc);
      digitus::launch::MonitorOptions mo;
      mo.ts = manifest.ts;
      monitor.emplace(*participant, mo);
    }
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    const std::uint64_t run_start_ns = digitus::node::now_ns();  // the dumps' clock
    incidents.set_run_start_ns(run_start_ns);
    // Machine stalls (a CPU that does not run at all) explain misses no node can prevent.
    std::optional<digitus::launch::StallWatch> stall_watch;
    if (!no_stall_watch) {
      stall_watch.emplace(digitus::launch::StallWatchOptions::for_sample_time(manifest.ts));
      stall_watch->start();
    }
    const int rc = sup.run(g_stop);
    std::vector<digitus::launch::Stall> stalls;
    if (stall_watch) {
      stall_watch->stop();
      stalls = stall_watch->stalls();
      incidents.set_stalls(stalls);
    }

    std::map<std::string, digitus::launch::FingerTrace> plant;
    bool have_plant = false;
    if (!plant_csv.empty()) {
      if (fs::exists(plant_csv)) {
        plant = digitus::launch::read_plant_log(plant_csv);
        have_plant = true;
      } else {
        std::cout << "[launch] plant log '" << plant_csv << "' not found: no energy, no plots\n";
      }
    }
    nlohmann::json report;
    if (monitor) {
      report = monitor->report(sup.reports(), have_plant ? &plant : nullptr,
                               stall_watch ? &stalls : nullptr);
      monitor.reset();
    } else {
      digitus::bus::ParticipantConfig pc;
      pc.vendor = digitus::bus::Vendor::kFake;
      pc.domain_id = 232;
      digitus::bus::Participant fake(pc);
      digitus::launch::Monitor empty(fake);
      report = empty.report(sup.reports(), have_plant ? &plant : nullptr);
    }
    report.update(incidents.incidents_report());  // incidents, incident_count, flight
    report["machine"] = stall_watch ? digitus::launch::stall_report(*stall_watch, run_start_ns) : nlohmann::json();
    report["manifest"] = manifest.path;
    // A critical finger that never became ACTIVE, or ended SAFE, fails the run (exit 1) even
    // when every process exited cleanly.
    int run_rc = rc;
    if (!no_monitor && critical != "none") {
      std::vector<std::string> names;
      if (critical != "all") {
        std::stringstream ss(critical);
        for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
      }
      const auto failed = digitus::launch::critical_failures(report, names);
      report["critical_failures"] = failed;
      for (const auto& f : failed) std::cout << "[launch] FAIL: critical finger " << f << '\n';
      if (!failed.empty() && run_rc == 0) run_rc = digitus::kExitRunTime;
    }
    report["exit_code"] = run_rc;
    std::cout << digitus::launch::format_table(report);
    if (!report_path.empty()) {
      std::ofstream out(report_path);
      if (!out) throw digitus::FileError("cannot write the report '" + report_path + "'");
      out << report.dump(2) << '\n';
      std::cout << "[launch] report written to " << report_path << '\n';
    }
    if (!plot_dir.empty() && have_plant) {
      for (const auto& f : digitus::launch::plot_plant_log(plant, plot_dir)) {
        std::cout << "[launch] plot " << f << '\n';
      }
    }
    return run_rc;
  } catch (const std::exception& e) {
    std::cerr << "digitus-launch: error: " << e.what() << '\n';
    return digitus::exit_code_of(e);
  }
}
