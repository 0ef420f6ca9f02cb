#pragma once
// A deploy manifest (deploy/manifests/*.yaml, docs/launch.md): which processes to start, on
// which board, with which arguments, environment, restart policy and start order.
#include <map>
#include <string>
#include <vector>

#include "digitus/node/realtime.hpp"

namespace digitus::launch {

enum class RestartPolicy { kNever, kOnFailure, kAlways };
const char* to_string(RestartPolicy p);

/// One process of the manifest.
struct NodeSpec {
  std::string name;        ///< unique; log prefix "[name]", log file logs/<name>.log
  std::string executable;  ///< a path, or a name looked up in the bin dirs, then in PATH
  std::vector<std::string> args;
  std::map<std::string, std::string> env;
  std::string board;  ///< key into Manifest::boards ("" = no board settings)
  RestartPolicy restart = RestartPolicy::kNever;
  int max_restarts = 3;           ///< restarts allowed over the whole run
  double backoff_s = 0.5;         ///< delay before the first restart; doubles each time
  double backoff_max_s = 5.0;     ///< cap of the doubling
  std::vector<std::string> depends_on;  ///< started (and ready) before this one
  std::string ready_log;  ///< ready once a log line contains this ("" = ready when started)
  double ready_timeout_s = 20.0;
  std::string dds;  ///< this node's vendor: wins over the board's, --dds and the manifest's
  bool bus_args = true;    ///< append --dds/--domain/--dds-profile (false for non-bus tools)
  bool critical = false;   ///< when it fails for good, stop the whole run
  bool ends_run = false;   ///< when it exits (e.g. a lockstep plant after --ticks), stop the run
  bool oneshot = false;    ///< a set-up step: ready once it exited with status 0 (never restarted)
  std::string status_name; ///< NodeStatus.node it publishes ("" = name; "prefix*" matches)
  /// Scheduling of this process (docs/realtime.md). A bus node gets it as --rt-* flags and
  /// applies it itself; any other process gets it from the launcher before exec. Without it
  /// a child runs at SCHED_OTHER whatever the launcher's own policy.
  node::RealtimeConfig realtime;
  int line = 0;            ///< manifest line, for messages
};

/// Per-board settings (the two-board split runs both boards on one machine today).
struct BoardSpec {
  std::string dds;          ///< vendor of the board's nodes ("" = --dds or the manifest's)
  std::string dds_profile;  ///< passed as --dds-profile ("{vendor}" expands in the node)
  std::map<std::string, std::string> env;
  /// IPv4 address of the board on the link between boards ("" = not given). Used only by
  /// `--board NAME --emit` (board_emit.hpp): unicast discovery to the peers, multicast off.
  std::string address;
};

/// DDS Security of the run (docs/security.md). When enabled, every bus node gets
/// `--security <dir>/<node name>` and the monitor `<dir>/monitor`; tools/digitus-pki makes
/// those directories from this manifest.
struct SecuritySpec {
  bool enabled = false;
  std::string dir;                         ///< digitus-pki output
  std::vector<std::string> estop_writers;  ///< identities allowed to write system/estop
  std::map<std::string, std::string> roles;  ///< node name -> role (default: by executable)
};

struct Manifest {
  std::string path;         ///< file it came from
  std::string description;
  std::string dds;          ///< default vendor ("" = the nodes' default)
  int domain = -1;          ///< default domain (-1 = not passed)
  double duration_s = 0;    ///< 0 = until SIGINT/SIGTERM or every node has ended
  double grace_s = 3.0;     ///< SIGTERM -> SIGKILL grace period
  double ts = 0.01;         ///< sample time the report integrates with
  std::string plant_csv;    ///< plant log the report reads energy (and plots) from
  std::string log_dir = "logs";  ///< per-node log files (relative: to the working directory)
  std::vector<std::string> bin_dirs;  ///< searched for bare executable names
  std::map<std::string, BoardSpec> boards;
  std::vector<NodeSpec> nodes;  ///< in a valid start order (dependencies first)
  SecuritySpec security;
};

/// Variables expanded in executable, args, env, plant_csv, log_dir, bin_dirs and profiles:
/// ${MANIFEST_DIR}, ${SOURCE_DIR}, ${BUILD_DIR}, ${OUT_DIR}, `--set NAME=VALUE`, then any
/// environment variable; ${NAME:-default} gives a default.
using Variables = std::map<std::string, std::string>;

/// Parses and validates a manifest. Throws FileError (unreadable, YAML syntax) or ConfigError
/// naming file:line, the field and what is allowed (unknown keys, duplicate names, unknown
/// dependency or board, dependency cycle, bad policy, negative durations).
Manifest load_manifest(const std::string& path, const Variables& vars = {});
/// Same from YAML text; `origin` names it in messages.
Manifest parse_manifest(const std::string& yaml_text, const std::string& origin,
                        const Variables& vars = {});

/// Expands ${NAME} / ${NAME:-default} from vars, then the environment, then the default; an
/// unknown name without default throws ConfigError.
std::string expand(const std::string& s, const Variables& vars, const std::string& where);

}  // namespace digitus::launch
