#include "digitus/node/runtime.hpp"


#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/common/fp.hpp"

namespace digitus::node {
namespace {
extern "C" void on_stop_signal(int /*sig*/) { process_stop_flag().store(true); }
}  // namespace

StopFlag& process_stop_flag() {
  static StopFlag flag{false};
  return flag;
}

NodeCli::NodeCli(std::string name, const std::string& description)
    : name_(std::move(name)), app_(name_ + ": " + description) {
  bus::add_bus_options(app_, bus_cli_);
  app_.add_option("--config", config_path_, "YAML config file (default: embedded defaults)");
  app_.add_flag("--print-config", print_config_, "print the effective config as YAML and exit");
  app_.add_option("--dispatch", dispatch_,
                  "where the step runs: thread (the node's own) | listener (the DDS thread "
                  "that delivered the input); overrides the config's dispatch (docs/realtime.md)");
  app_.add_option("--rt-policy", rt_.policy,
                  "scheduling policy: inherit | other | batch | idle | fifo | rr (overrides the "
                  "config's realtime.policy; docs/realtime.md)");
  app_.add_option("--rt-priority", rt_.priority, "priority 1..99 for fifo/rr");
  app_.add_option("--rt-cpus", rt_.cpus, "CPU affinity, e.g. 1 or 0,1");
  app_.add_flag("--rt-lock-memory", rt_.lock_memory,
                "lock all memory (mlockall) and pre-fault the stack");
  app_.add_option("--rt-cpu-latency-us", rt_.cpu_latency_us,
                  "hold this CPU idle latency (us, 0..1000000; PM QoS /dev/cpu_dma_latency)");
}

Dispatch parse_dispatch(const std::string& name, const std::string& where) {
  if (name == "thread") return Dispatch::kThread;
  if (name == "listener") return Dispatch::kListener;
  throw ConfigError(where + ": unknown dispatch '" + name + "' (allowed: thread, listener)");
}

const char* to_string(Dispatch d) { return d == Dispatch::kThread ? "thread" : "listener"; }

RealtimeConfig NodeCli::effective_realtime(const YAML::Node& config) const {
  const std::string where = config_path_.empty() ? "command line" : config_path_;
  RealtimeConfig c = realtime_from_yaml(config["realtime"], where);
  if (!rt_.policy.empty()) {
    c.policy = parse_sched_policy(rt_.policy, "--rt-policy");
    if (rt_.priority < 0) c.priority = 0;  // a new policy does not keep the file's priority
  }
  if (rt_.priority >= 0) c.priority = rt_.priority;
  if (!rt_.cpus.empty()) c.cpus = parse_cpu_list(rt_.cpus, "--rt-cpus");
  if (rt_.lock_memory) c.lock_memory = true;
  if (rt_.cpu_latency_us) c.cpu_latency_us = rt_.cpu_latency_us;
  c.validate(!rt_.policy.empty() || rt_.priority >= 0 ? "--rt-policy/--rt-priority"
             : rt_.cpu_latency_us                     ? "--rt-cpu-latency-us"
                                                      : where);
  return c;
}

Dispatch NodeCli::effective_dispatch(const YAML::Node& config) const {
  // --dispatch, else the config's dispatch:, else DIGITUS_DISPATCH, else thread.
  std::string d = dispatch_;
  if (d.empty()) yaml_get(config, "dispatch", d, config_path_);
  if (const char* env = std::getenv("DIGITUS_DISPATCH"); d.empty() && env && *env) d = env;
  return d.empty() ? Dispatch::kThread : parse_dispatch(d, "--dispatch / dispatch:");
}

int NodeCli::run(int argc, char** argv, const std::function<int(const NodeContext&)>& body) {
  flush_subnormals_to_zero();  // before any DDS thread exists: they inherit it
  if (const int rc = parse_command_line(app_, argc, argv, name_.c_str()); rc >= 0) return rc;
  try {
    const YAML::Node config = load_yaml(config_path_);  // read once for the runtime's keys
    const RealtimeConfig rt = effective_realtime(config);
    if (print_config_ && printer_) {
      std::cout << printer_(config_path_) << "realtime: " << rt.to_yaml() << "\n";
      return 0;
    }
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    const NodeContext ctx{bus_cli_.finish(name_), config_path_, process_stop_flag(), rt,
                          effective_dispatch(config)};
    // Before the body makes its participant: the vendor's threads inherit the setting.
    const std::string rt_line = apply_realtime(rt);
    // The log's writer thread, made now (its ring then falls under lock_memory); it sets
    // itself to SCHED_OTHER (log_sink.hpp).
    LogSink& log = log_sink();
    if (!rt_line.empty()) log.printf("%s: %s\n", name_.c_str(), rt_line.c_str());
    const int rc = body(ctx);
    (void)log.flush();
    return rc;
  } catch (const std::exception& e) {
    LogSink& log = log_sink();
    log.printf("%s: error: %s\n", name_.c_str(), e.what());
    (void)log.flush();
    return exit_code_of(e);  // 2 bad input, 1 failure at run time (exit_code.hpp)
  }
}

StepStats::StepStats(std::size_t window) : ring_(window, 0.0), scratch_(window, 0.0) {}

void StepStats::add(double us) noexcept {
  ring_[next_] = us;
  next_ = (next_ + 1) % ring_.size();
  ++count_;
  max_ = std::max(max_, us);
}

StepStats::Summary StepStats::summary() {
  Summary s;
  s.count = count_;
  s.max_us = max_;
  const std::size_t n = std::min<std::uint64_t>(count_, ring_.size());
  if (n == 0) return s;
  std::copy(ring_.begin(), ring_.begin() + static_cast<long>(n), scratch_.begin());
  auto mid = scratch_.begin() + static_cast<long>(n / 2);
  std::nth_element(scratch_.begin(), mid, scratch_.begin() + static_cast<long>(n));
  s.median_us = *mid;
  auto p99 = scratch_.begin() + static_cast<long>(std::min(n - 1, (n * 99) / 100));
  std::nth_element(scratch_.begin(), p99, scratch_.begin() + static_cast<long>(n));
  s.p99_us = *p99;
  return s;
}

bus::NodeStatus node_status(std::string_view name, std::uint64_t stamp_ns, std::uint64_t seq,
                            StepStats& stats, std::uint64_t deadline_misses) {
  bus::NodeStatus st;
  (void)st.node.assign(name);
  st.stamp_ns = stamp_ns;
  st.seq = seq;
  const StepStats::Summary s = stats.summary();
  st.step_median_us = s.median_us;
  st.step_p99_us = s.p99_us;
  st.step_max_us = s.max_us;
  st.deadline_misses = deadline_misses;
  return st;
}

YAML::Node load_yaml(const std::string& path) {
  if (path.empty()) return YAML::Node(YAML::NodeType::Map);
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw FileError("cannot open config file " + path);
  } catch (const YAML::ParserException& e) {
    throw FileError("config file " + path + " is not valid YAML: " + e.what());
  }
}

namespace {
void check_keys(const YAML::Node& n, const std::vector<const char*>& allowed,
                const std::string& where) {
  if (!n || n.IsNull()) return;
  if (!n.IsMap()) throw ConfigError(where + ": expected a mapping of settings");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar())  // "? [a]: x": a list or map as a key names no field
      throw ConfigError(where + ":" + std::to_string(kv.first.Mark().line + 1) +
                        ": a key must be a plain name, not a list or a mapping");
    const auto key = kv.first.as<std::string>();
    bool ok = false;
    std::string list;
    for (const char* a : allowed) {
      ok = ok || key == a;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    if (!ok) {
      throw ConfigError(where + ":" + std::to_string(kv.first.Mark().line + 1) +
                        ": unknown field '" + key + "' (allowed: " + list + ")");
    }
  }
}
}  // namespace

void yaml_check_keys(const YAML::Node& n, std::initializer_list<const char*> allowed,
                     const std::string& where) {
  check_keys(n, std::vector<const char*>(allowed), where);
}

void yaml_check_node_keys(const YAML::Node& n, std::initializer_list<const char*> allowed,
                          const std::string& where) {
  std::vector<const char*> all(allowed);
  all.push_back("realtime");  // read by NodeCli (realtime.hpp), the same for every node
  all.push_back("dispatch");
  check_keys(n, all, where);
}

}  // namespace digitus::node
