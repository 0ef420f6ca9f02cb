#pragma once
// Starts, supervises and stops the processes of a manifest (docs/launch.md).
//  - Each child runs in its own process group (setpgid), with stdin on /dev/null, stdout and
//    stderr on one pipe; every line goes to "<log_dir>/<name>.log" and, prefixed "[name] ",
//    to the launcher's output. The child gets PR_SET_PDEATHSIG(SIGKILL), the launcher is a
//    child subreaper: a crashed launcher leaves no orphans, grandchildren are reaped too.
//  - Start order: a node starts once every node it depends on is ready (started, and its
//    ready_log line seen when it has one).
//  - Restart policy per node (never | on-failure | always, max_restarts, exponential backoff).
//  - Stop (stop flag, duration, or a critical node failing for good): SIGTERM to every
//    group, SIGKILL to what is left after the grace period, everything reaped.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "digitus/launch/manifest.hpp"

namespace digitus::launch {

struct SupervisorOptions {
  std::string dds;          ///< --dds passed to bus nodes ("" = manifest's, else none)
  int domain = -1;          ///< --domain passed to bus nodes (-1 = manifest's, else none)
  double duration_s = -1;   ///< -1 = manifest's; 0 = until stop or every node ended
  double grace_s = -1;      ///< -1 = manifest's
  std::string log_dir;      ///< "" = manifest's
  /// Receives every output line ("[name] text" and "[launch] ..."); default: stdout.
  std::function<void(const std::string&)> sink;
  /// Sees every child line first (node name, text), e.g. IncidentLog::add; when it returns
  /// true the line goes to the node's log file only, not to `sink` (flight recorder dumps).
  std::function<bool(const std::string& name, const std::string& line)> on_line;
  /// Called once when the run starts stopping, before the first SIGTERM.
  std::function<void()> on_stopping;
};

/// What happened to one node.
struct NodeReport {
  std::string name;
  std::string status_name;
  int starts = 0;
  int restarts = 0;
  int last_exit_code = 0;     ///< exit status of the last run (when it exited)
  int last_signal = 0;        ///< signal that ended the last run (0 = none)
  bool failed = false;        ///< failed for good (exec error, out of restarts, not ready)
  bool killed = false;        ///< needed SIGKILL at stop
  double cpu_s = 0;           ///< user + system CPU of all its runs (wait4 rusage), s
  double alive_s = 0;         ///< wall time its runs were alive, s
  std::string note;
};

class Supervisor {
 public:
  Supervisor(Manifest manifest, SupervisorOptions options);
  /// Kills and reaps whatever is still running.
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// The full command line of a node (executable resolved, bus flags appended).
  std::vector<std::string> command_line(const NodeSpec& node) const;

  /// Runs until `stop` is set, the duration ends, every node has ended, or a critical node
  /// fails for good; then stops everything. Returns 0 when no node failed for good, else 1.
  int run(const std::atomic<bool>& stop);

  /// Per node, in start order (valid during and after run()).
  std::vector<NodeReport> reports() const;
  const Manifest& manifest() const { return manifest_; }

 private:
  struct Proc;
  void start(Proc& p, double now);
  void pump(int timeout_ms);
  void reap(double now, bool stopping);
  void stop_all();
  void reap_adopted();
  void say(const std::string& line);

  Manifest manifest_;
  SupervisorOptions options_;
  std::vector<Proc> procs_;
  bool run_over_ = false;  // a node with ends_run exited
};

}  // namespace digitus::launch
