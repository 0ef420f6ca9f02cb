#include "digitus/node/realtime.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::node {
namespace {

struct PolicyName {
  SchedPolicy policy;
  const char* name;
  int linux_policy;
};
constexpr PolicyName kPolicies[] = {
    {SchedPolicy::kInherit, "inherit", -1},      {SchedPolicy::kOther, "other", SCHED_OTHER},
    {SchedPolicy::kBatch, "batch", SCHED_BATCH}, {SchedPolicy::kIdle, "idle", SCHED_IDLE},
    {SchedPolicy::kFifo, "fifo", SCHED_FIFO},    {SchedPolicy::kRr, "rr", SCHED_RR}};

bool needs_priority(SchedPolicy p) { return p == SchedPolicy::kFifo || p == SchedPolicy::kRr; }

int linux_policy(SchedPolicy p) {
  for (const auto& e : kPolicies)
    if (e.policy == p) return e.linux_policy;
  return -1;
}

const char* linux_policy_name(int p) {
  switch (p) {
    case SCHED_OTHER:
      return "SCHED_OTHER";
    case SCHED_BATCH:
      return "SCHED_BATCH";
    case SCHED_IDLE:
      return "SCHED_IDLE";
    case SCHED_FIFO:
      return "SCHED_FIFO";
    case SCHED_RR:
      return "SCHED_RR";
    default:
      return "an unknown policy";
  }
}

std::string line_of(const YAML::Node& n, const std::string& where) {
  return where + ":" + std::to_string(n.Mark().line + 1);
}

/// Touches `bytes` of stack so that its pages are resident (and, after mlockall, locked):
/// the loop's deepest frames then never take a page fault.
void prefault_stack() noexcept {
  constexpr std::size_t kBytes = 256 * 1024;
  volatile unsigned char buf[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) buf[i] = 0;
  (void)buf[0];  // read back: the writes are kept (volatile) and the buffer is used
}

std::string permission_hint() {
  struct rlimit rl {};
  std::string rtprio = "?";
  if (::getrlimit(RLIMIT_RTPRIO, &rl) == 0)
    rtprio = rl.rlim_cur == RLIM_INFINITY ? "unlimited" : std::to_string(rl.rlim_cur);
  return "uid " + std::to_string(::geteuid()) + ", RLIMIT_RTPRIO " + rtprio;
}

}  // namespace

SchedPolicy parse_sched_policy(const std::string& name, const std::string& where) {
  std::string list;
  for (const auto& e : kPolicies) {
    if (name == e.name) return e.policy;
    list += (list.empty() ? "" : ", ") + std::string(e.name);
  }
  throw ConfigError(where + ": unknown scheduling policy '" + name + "' (allowed: " + list + ")");
}

const char* to_string(SchedPolicy p) {
  for (const auto& e : kPolicies)
    if (e.policy == p) return e.name;
  return "?";
}

void RealtimeConfig::validate(const std::string& where) const {
  if (needs_priority(policy)) {
    if (priority < 1 || priority > 99)
      throw ConfigError(where + ": realtime priority " + std::to_string(priority) + " for policy " +
                        to_string(policy) + " out of range (allowed: 1..99)");
  } else if (priority != 0) {
    throw ConfigError(where + ": realtime priority " + std::to_string(priority) +
                      " given for policy " + to_string(policy) +
                      " (allowed: 0; a priority needs policy fifo or rr)");
  }
  if (cpu_latency_us && (*cpu_latency_us < 0 || *cpu_latency_us > kMaxCpuLatencyUs))
    throw ConfigError(where + ": realtime cpu_latency_us " + std::to_string(*cpu_latency_us) +
                      " out of range (allowed: 0.." + std::to_string(kMaxCpuLatencyUs) +
                      " us, or absent for no request)");
  for (int c : cpus)
    if (c < 0 || c >= CPU_SETSIZE)
      throw ConfigError(where + ": realtime cpu " + std::to_string(c) +
                        " out of range (allowed: 0.." + std::to_string(CPU_SETSIZE - 1) + ")");
}

std::vector<std::string> RealtimeConfig::to_flags() const {
  std::vector<std::string> f;
  if (policy != SchedPolicy::kInherit) {
    f.insert(f.end(), {"--rt-policy", to_string(policy)});
    if (needs_priority(policy)) f.insert(f.end(), {"--rt-priority", std::to_string(priority)});
  }
  if (!cpus.empty()) {
    std::string l;
    for (int c : cpus) l += (l.empty() ? "" : ",") + std::to_string(c);
    f.insert(f.end(), {"--rt-cpus", l});
  }
  if (lock_memory) f.emplace_back("--rt-lock-memory");
  if (cpu_latency_us) f.insert(f.end(), {"--rt-cpu-latency-us", std::to_string(*cpu_latency_us)});
  return f;
}

std::string RealtimeConfig::to_yaml() const {
  std::ostringstream o;
  o << "{policy: " << to_string(policy) << ", priority: " << priority << ", cpus: [";
  for (std::size_t i = 0; i < cpus.size(); ++i) o << (i ? ", " : "") << cpus[i];
  o << "], lock_memory: " << (lock_memory ? "true" : "false");
  if (cpu_latency_us) o << ", cpu_latency_us: " << *cpu_latency_us;
  o << "}";
  return o.str();
}

std::vector<int> parse_cpu_list(const std::string& list, const std::string& where) {
  std::vector<int> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v < 0)
      throw ConfigError(where + ": cpu list '" + list +
                        "' is not a comma-separated list of CPU numbers (e.g. 1 or 0,1)");
    out.push_back(v);
  }
  if (out.empty()) throw ConfigError(where + ": empty cpu list");
  return out;
}

RealtimeConfig realtime_from_yaml(const YAML::Node& n, const std::string& where) {
  RealtimeConfig c;
  if (!n || n.IsNull()) return c;
  if (!n.IsMap())
    throw ConfigError(line_of(n, where) +
                      ": 'realtime' must be a mapping {policy, priority, cpus, lock_memory, "
                      "cpu_latency_us}");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar())
      throw ConfigError(line_of(kv.first, where) +
                        ": a key of 'realtime' must be a plain name, not a list or a mapping");
    const auto key = kv.first.as<std::string>();
    const std::string at = line_of(kv.first, where);
    try {
      if (key == "policy") {
        c.policy = parse_sched_policy(kv.second.as<std::string>(), at + ": realtime.policy");
      } else if (key == "priority") {
        c.priority = kv.second.as<int>();
      } else if (key == "cpus") {
        if (kv.second.IsSequence()) {
          for (const auto& e : kv.second) c.cpus.push_back(e.as<int>());
        } else {
          c.cpus = parse_cpu_list(kv.second.as<std::string>(), at + ": realtime.cpus");
        }
      } else if (key == "lock_memory") {
        c.lock_memory = kv.second.as<bool>();
      } else if (key == "cpu_latency_us") {
        c.cpu_latency_us = kv.second.as<int>();  // its range: validate(), below
      } else {
        throw ConfigError(at + ": unknown field 'realtime." + key +
                          "' (allowed: policy, priority, cpus, lock_memory, cpu_latency_us)");
      }
    } catch (const YAML::Exception&) {
      throw ConfigError(at + ": field 'realtime." + key + "' has the wrong type");
    }
  }
  c.validate(where);
  return c;
}

KernelPreemption parse_kernel_preemption(const std::string& debugfs_preempt,
                                         const std::string& cmdline,
                                         const std::string& uname_version,
                                         const std::string& kernel_config) {
  auto words = [](const std::string& text) {
    std::vector<std::string> w;
    std::istringstream in(text);
    for (std::string t; in >> t;) w.push_back(t);
    return w;
  };
  auto has_word = [&](const std::string& text, const std::string& word) {
    for (const auto& t : words(text))
      if (t == word) return true;
    return false;
  };
  // The kernel's own report of its current mode (PREEMPT_DYNAMIC kernels, debugfs mounted).
  for (const auto& t : words(debugfs_preempt))
    if (t.size() > 2 && t.front() == '(' && t.back() == ')')
      return {t.substr(1, t.size() - 2), "/sys/kernel/debug/sched/preempt"};
  // The build's choice (Kconfig "Preemption Model": one of NONE, VOLUNTARY, PREEMPT, LAZY;
  // PREEMPT_RT on top). Lines are "CONFIG_X=y" exactly.
  std::string built;
  {
    std::istringstream in(kernel_config);
    for (std::string l; std::getline(in, l);) {
      if (l == "CONFIG_PREEMPT_RT=y") built = "rt";
      if (built != "rt") {
        if (l == "CONFIG_PREEMPT_NONE=y") built = "none";
        if (l == "CONFIG_PREEMPT_VOLUNTARY=y") built = "voluntary";
        if (l == "CONFIG_PREEMPT=y") built = "full";
        if (l == "CONFIG_PREEMPT_LAZY=y") built = "lazy";
      }
    }
  }
  if (has_word(uname_version, "PREEMPT_RT") || built == "rt") return {"rt", "PREEMPT_RT kernel"};
  if (has_word(uname_version, "PREEMPT_DYNAMIC")) {
    // The boot parameter picks the mode of a dynamic kernel (kernel-parameters.txt).
    for (const auto& t : words(cmdline))
      if (t.rfind("preempt=", 0) == 0) {
        const std::string m = t.substr(8);
        if (m == "none" || m == "voluntary" || m == "full" || m == "lazy")
          return {m, "/proc/cmdline " + t};
      }
  }
  if (!built.empty()) return {built, "kernel config (the build's default)"};
  if (!has_word(uname_version, "PREEMPT_DYNAMIC") && has_word(uname_version, "PREEMPT"))
    return {"full", "uname -v PREEMPT"};
  return {"", "not readable here (no debugfs, boot parameter or kernel config)"};
}

KernelPreemption kernel_preemption() noexcept {
  try {
    auto slurp = [](const char* path) {
      std::ifstream in(path);
      std::ostringstream s;
      s << in.rdbuf();
      return in ? s.str() : std::string();
    };
    struct utsname u {};
    const bool have_uname = ::uname(&u) == 0;
    const std::string version = have_uname ? u.version : "";
    const std::string config =
        have_uname ? slurp((std::string("/boot/config-") + u.release).c_str()) : "";
    return parse_kernel_preemption(slurp("/sys/kernel/debug/sched/preempt"), slurp("/proc/cmdline"),
                                   version, config);
  } catch (...) {
    return {};
  }
}

std::string apply_realtime(const RealtimeConfig& c) noexcept {
  if (c.is_default()) return "";
  try {
    std::string out = "realtime:";
    bool first = true;
    auto add = [&](const std::string& s) {
      out += (first ? " " : "; ") + s;
      first = false;
    };
    if (c.policy != SchedPolicy::kInherit) {
      const int pol = linux_policy(c.policy);
      struct sched_param sp {};
      sp.sched_priority = needs_priority(c.policy) ? c.priority : 0;
      std::string what = linux_policy_name(pol);
      if (needs_priority(c.policy)) what += " priority " + std::to_string(c.priority);
      // 0 = the calling thread; threads it creates later inherit the setting.
      if (::sched_setscheduler(0, pol, &sp) == 0) {
        add(what);
        // Said once per node, with the setting it weakens: on this kernel a woken real-time
        // thread waits for whatever task is in the kernel on its CPU.
        if (needs_priority(c.policy)) {
          if (const KernelPreemption k = kernel_preemption(); k.delays_realtime())
            add("kernel preemption is '" + k.model + "' (" + k.source +
                "): a woken real-time thread waits until the task on its CPU leaves the "
                "kernel; boot with preempt=full or a PREEMPT_RT kernel");
        }
      } else {
        const int err = errno;
        add(what + " NOT applied (" + std::strerror(err) + "; " + permission_hint() +
            "): running at " + linux_policy_name(::sched_getscheduler(0)));
      }
    }
    if (!c.cpus.empty()) {
      cpu_set_t set;
      CPU_ZERO(&set);
      std::string l;
      for (int cpu : c.cpus) {
        CPU_SET(cpu, &set);
        l += (l.empty() ? "" : ",") + std::to_string(cpu);
      }
      if (::sched_setaffinity(0, sizeof set, &set) == 0)
        add("cpus [" + l + "]");
      else
        add("cpus [" + l + "] NOT applied (" + std::strerror(errno) + ")");
    }
    if (c.cpu_latency_us) {
      // PM QoS (the kernel's Documentation/power/pm_qos_interface.rst): a 32-bit value written
      // to /dev/cpu_dma_latency is a request held while the file stays open; the descriptor
      // is kept until the process exits (close-on-exec: no child inherits the request).
      const int fd = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
      const std::int32_t v = *c.cpu_latency_us;
      const std::string what = "CPU idle latency " + std::to_string(v) + " us";
      if (fd >= 0 && ::write(fd, &v, sizeof v) == static_cast<ssize_t>(sizeof v)) {
        add(what + " (/dev/cpu_dma_latency, held while the node runs)");
      } else {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        add(what + " NOT applied (/dev/cpu_dma_latency: " + std::strerror(err) + ")");
      }
    }
    if (c.lock_memory) {
      if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        prefault_stack();
        add("memory locked, stack pre-faulted");
      } else {
        add(std::string("memory NOT locked (") + std::strerror(errno) + ")");
      }
    }
    return out;
  } catch (...) {  // std::string may throw bad_alloc; applying never fails the node
    return "realtime: could not report the setting";
  }
}

void reset_to_normal_scheduling() noexcept {
  struct sched_param sp {};
  sp.sched_priority = 0;
  (void)::sched_setscheduler(0, SCHED_OTHER, &sp);
  (void)::setpriority(PRIO_PROCESS, 0, 0);
  cpu_set_t all;
  CPU_ZERO(&all);
  for (int i = 0; i < CPU_SETSIZE; ++i) CPU_SET(i, &all);
  (void)::sched_setaffinity(0, sizeof all, &all);
}

void apply_scheduling_in_child(const RealtimeConfig& c) noexcept {
  if (c.policy != SchedPolicy::kInherit) {
    struct sched_param sp {};
    sp.sched_priority = needs_priority(c.policy) ? c.priority : 0;
    (void)::sched_setscheduler(0, linux_policy(c.policy), &sp);
  }
  if (!c.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : c.cpus) CPU_SET(cpu, &set);
    (void)::sched_setaffinity(0, sizeof set, &set);
  }
}

}  // namespace digitus::node
