#pragma once
// The shared frame of every Digitus node process (Fast DDS examples' run()/stop() pattern):
//
//   int main(int argc, char** argv) {
//     digitus::node::NodeCli cli("digitus-gateway", "the only writer of actuation");
//     GatewayConfig cfg;  cli.app().add_option("--ts", cfg.ts, ...);
//     return cli.run(argc, argv, [&](const digitus::node::NodeContext& ctx) {
//       bus::Participant p(ctx.bus);  Gateway g(p, load_config(ctx.config_path));
//       return g.run(ctx.stop);          // returns when ctx.stop is set
//     });
//   }
//
// run() parses the command line (bus flags, --config FILE, --print-config, --rt-*), applies
// the real-time setting (the config's `realtime:`, overridden by --rt-* flags; realtime.hpp)
// before the body creates any DDS participant, installs SIGINT/SIGTERM handlers that set the
// stop flag, calls the body and maps exceptions to a one-line error and exit code 2. Nothing
// here is on the per-cycle path.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>

#include "digitus/bus/cli.hpp"
#include "digitus/bus/messages.hpp"
#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "digitus/node/log_sink.hpp"
#include "digitus/node/realtime.hpp"

namespace digitus::node {

/// Where a node's step runs (node::Executor): on the executor's own thread, woken by the
/// vendor's thread that delivered an input, or right in that vendor thread.
enum class Dispatch : std::uint8_t { kThread, kListener };
/// "thread" | "listener"; ConfigError listing the names.
Dispatch parse_dispatch(const std::string& name, const std::string& where);
const char* to_string(Dispatch d);

/// Set by SIGINT/SIGTERM (and by tests); bodies poll it or wait on it with a timeout.
using StopFlag = std::atomic<bool>;

struct NodeContext {
  bus::ParticipantConfig bus;  ///< vendor, domain, profile from flags/environment
  std::string config_path;     ///< --config FILE, empty for the embedded defaults
  const StopFlag& stop;
  RealtimeConfig realtime;  ///< the setting applied before the body ran
  /// Where the node's step runs (executor.hpp): --dispatch, else the config's `dispatch:`.
  Dispatch dispatch = Dispatch::kThread;

  /// The bus config for a node running at sample time ts_s: its control streams' deadlines
  /// and leases follow it (bus::topic_qos).
  [[nodiscard]] bus::ParticipantConfig participant_config(double ts_s) const {
    bus::ParticipantConfig c = bus;
    c.sample_time_s = ts_s;
    c.validate();
    return c;
  }
};

class NodeCli {
 public:
  NodeCli(std::string name, const std::string& description);
  /// For the node's own flags (add them before run()).
  CLI::App& app() { return app_; }
  /// When set, --print-config prints this (the effective YAML config) and exits 0.
  void set_config_printer(std::function<std::string(const std::string& config_path)> f) {
    printer_ = std::move(f);
  }
  /// Parses, then runs body(ctx) until it returns; returns the process exit code.
  int run(int argc, char** argv, const std::function<int(const NodeContext&)>& body);

 private:
  std::string name_;
  CLI::App app_;
  bus::BusCli bus_cli_;
  std::string config_path_;
  bool print_config_ = false;
  std::string dispatch_;
  struct RtFlags {
    std::string policy, cpus;
    int priority = -1;
    bool lock_memory = false;
    std::optional<int> cpu_latency_us;
  } rt_;
  RealtimeConfig effective_realtime(const YAML::Node& config) const;
  Dispatch effective_dispatch(const YAML::Node& config) const;
  std::function<std::string(const std::string&)> printer_;
};

/// The process-wide stop flag the signal handlers set.
StopFlag& process_stop_flag();

/// Monotonic nanoseconds (CLOCK_MONOTONIC via steady_clock).
inline std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

/// Step-time statistics over the last N steps, for NodeStatus (median, p99, max in us).
/// add() is allocation-free; summary() sorts a preallocated copy (call it at status rate).
class StepStats {
 public:
  explicit StepStats(std::size_t window = 1024);
  void add(double us) noexcept;
  struct Summary {
    double median_us = 0, p99_us = 0, max_us = 0;
    std::uint64_t count = 0;
  };
  [[nodiscard]] Summary summary();

 private:
  std::vector<double> ring_, scratch_;
  std::size_t next_ = 0;
  std::uint64_t count_ = 0;
  double max_ = 0;
};

/// A NodeStatus with what every node fills alike: its name (at most 31 characters), stamp,
/// seq, the step-time summary of `stats` and the deadline misses. The caller sets mode and
/// text. Call at status rate (it takes stats.summary()).
bus::NodeStatus node_status(std::string_view name, std::uint64_t stamp_ns, std::uint64_t seq,
                            StepStats& stats, std::uint64_t deadline_misses);

/// Loads a YAML config file (FileError naming the path when missing or unparsable); an empty
/// path gives an empty node (the embedded defaults apply).
YAML::Node load_yaml(const std::string& path);

/// Reads the scalar `key` of a config mapping into `out` when present; ConfigError naming
/// `where` (the file), the line and the key when it has the wrong type.
template <class T>
void yaml_get(const YAML::Node& n, const char* key, T& out, const std::string& where) {
  const YAML::Node v = n[key];
  if (!v) return;
  try {
    out = v.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where + ":" + std::to_string(v.Mark().line + 1) + ": field '" + key +
                      "' has the wrong type");
  }
}

/// A command-line override of a config field (an empty optional: not given). The value is
/// set and then checked by the config's own validator, the one its YAML twin goes through, so
/// `--ts 0` is refused exactly as `ts: 0` is; the message names the flag and its value.
template <class T, class Validate>
void override_field(const char* flag, const std::optional<T>& value, T& field,
                    Validate&& validate) {
  if (!value) return;
  field = *value;
  try {
    validate();
  } catch (const ConfigError& e) {
    std::ostringstream v;
    v << *value;
    throw ConfigError(std::string(flag) + " " + v.str() + ": " + e.what());
  }
}

/// ConfigError naming file, line and the allowed keys for a key of `n` not in `allowed`.
void yaml_check_keys(const YAML::Node& n, std::initializer_list<const char*> allowed,
                     const std::string& where);
/// The same for the top level of a node's config file: also allows the keys every node takes
/// from the runtime (`realtime`, realtime.hpp), which NodeCli reads itself.
void yaml_check_node_keys(const YAML::Node& n, std::initializer_list<const char*> allowed,
                          const std::string& where);

}  // namespace digitus::node
