#pragma once
// A process's real-time setting (scheduling policy, priority, CPUs, locked memory), one
// definition for every node's YAML (`realtime:`), its command line (--rt-*), the launcher's
// manifest entries and systemd units (docs/realtime.md).
//
// A node applies it in-process at start-up, before its DDS participant exists: threads made
// later inherit the creating thread's policy, priority and CPU mask (pthread's default
// PTHREAD_INHERIT_SCHED, sched(7)), so the vendor's receive and event threads run at the same
// setting (both Fast DDS 2.9 and Cyclone DDS 0.10 create theirs when the participant is made).
// Where it is not permitted (not root, RLIMIT_RTPRIO 0) the node says so in one line and runs
// on at its inherited setting; it never fails for it.
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace digitus::node {

enum class SchedPolicy { kInherit, kOther, kBatch, kIdle, kFifo, kRr };

/// "inherit" | "other" | "batch" | "idle" | "fifo" | "rr"; ConfigError listing the names.
SchedPolicy parse_sched_policy(const std::string& name, const std::string& where);
const char* to_string(SchedPolicy p);

struct RealtimeConfig {
  /// kInherit (default): leave the policy the process was started with.
  SchedPolicy policy = SchedPolicy::kInherit;
  int priority = 0;          ///< 1..99 for fifo/rr; 0 for the others
  std::vector<int> cpus;     ///< CPU affinity; empty = leave it
  bool lock_memory = false;  ///< mlockall(current|future) and a pre-faulted stack
  /// The CPU idle latency the node holds while it runs (PM QoS, /dev/cpu_dma_latency), in
  /// us: 0 keeps every CPU out of idle states it would wake late from (a halted vCPU, a deep
  /// C-state), so a timer or a wake-up finds it running; none (default): no request. The
  /// request is system-wide and the lowest one held wins; it costs power (idle CPUs poll).
  std::optional<int> cpu_latency_us;
  static constexpr int kMaxCpuLatencyUs = 1000000;

  /// ConfigError naming `where`, the field and the allowed range.
  void validate(const std::string& where) const;
  /// True when applying it would change nothing.
  [[nodiscard]] bool is_default() const {
    return policy == SchedPolicy::kInherit && cpus.empty() && !lock_memory && !cpu_latency_us;
  }
  /// The command-line flags that give this setting to a node (empty when default).
  [[nodiscard]] std::vector<std::string> to_flags() const;
  /// One-line YAML flow map: {policy: fifo, priority: 20, cpus: [1], lock_memory: true}, and
  /// cpu_latency_us when set.
  [[nodiscard]] std::string to_yaml() const;
};

/// The `realtime:` mapping of a config (keys policy, priority, cpus, lock_memory,
/// cpu_latency_us; unknown keys and wrong types: ConfigError naming `where` and the line). A
/// null node: defaults.
RealtimeConfig realtime_from_yaml(const YAML::Node& n, const std::string& where);
/// "0,1" or "1" -> {0, 1}; ConfigError on anything else.
std::vector<int> parse_cpu_list(const std::string& list, const std::string& where);

/// Applies `c` to the calling thread (and so to every thread it creates later) and, for
/// lock_memory and cpu_latency_us, to the process (the PM QoS request is held until exit).
/// Never throws: returns one line for the log saying what was applied and what was not
/// permitted and why ("" when c is default).
std::string apply_realtime(const RealtimeConfig& c) noexcept;

/// The running kernel's preemption model: whether a woken real-time thread preempts a task
/// that is in the kernel at once ("full", "lazy" for the kernel's own threads only, "rt" a
/// PREEMPT_RT kernel), or waits until that task returns to user space or yields ("none",
/// "voluntary"); "" when it cannot be told. docs/realtime.md "Kernel preemption".
struct KernelPreemption {
  std::string model;   ///< "rt" | "full" | "lazy" | "voluntary" | "none" | ""
  std::string source;  ///< where it was read, e.g. "/proc/cmdline preempt=none"
  /// True for the models in which a woken real-time thread waits for kernel work.
  [[nodiscard]] bool delays_realtime() const { return model == "none" || model == "voluntary"; }
};
/// From the texts of /sys/kernel/debug/sched/preempt (the current mode in parentheses, e.g.
/// "none voluntary (full) lazy"; "" when unreadable), /proc/cmdline, `uname -v`
/// (utsname.version: "PREEMPT_RT", "PREEMPT_DYNAMIC", "PREEMPT" or none of these) and the
/// kernel's build configuration (/boot/config-<release>, Debian's; "" when absent), in that
/// order of precedence: the current mode, a PREEMPT_RT kernel, the boot parameter of a
/// dynamic kernel, the build's choice (CONFIG_PREEMPT_NONE / _VOLUNTARY / CONFIG_PREEMPT /
/// _LAZY / _RT).
KernelPreemption parse_kernel_preemption(const std::string& debugfs_preempt,
                                         const std::string& cmdline,
                                         const std::string& uname_version,
                                         const std::string& kernel_config = "");
/// parse_kernel_preemption of this machine's files. Never throws ("" model on failure).
KernelPreemption kernel_preemption() noexcept;

/// What the launcher does in every child between fork and exec: SCHED_OTHER at nice 0 and
/// every online CPU, so no child inherits the launcher's own real-time setting unless its
/// manifest entry asks for one. Async-signal-safe (only system calls).
void reset_to_normal_scheduling() noexcept;
/// Policy, priority and CPUs of `c` for the calling process, between fork and exec:
/// async-signal-safe (system calls only; errors ignored: the child cannot report them, and
/// the launcher logs the setting it asked for). Memory locking and the CPU latency request
/// are not done (they do not survive exec; the manifest refuses them for such a process).
void apply_scheduling_in_child(const RealtimeConfig& c) noexcept;

}  // namespace digitus::node
