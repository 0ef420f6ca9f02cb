// The real-time setting (nodes/runtime realtime.hpp): YAML and flags into one RealtimeConfig,
// errors that name the field, and the mechanism the nodes rely on: a setting applied to a
// thread is inherited by the threads it creates (so the DDS vendor's threads get it).
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "digitus/common/error.hpp"
#include "digitus/node/realtime.hpp"
#include "digitus/node/runtime.hpp"

using digitus::ConfigError;
using namespace digitus::node;

namespace {
RealtimeConfig from(const std::string& yaml) {
  return realtime_from_yaml(YAML::Load(yaml)["realtime"], "test.yaml");
}
bool root() { return ::geteuid() == 0; }
}  // namespace

TEST_CASE("realtime: YAML mapping with every field") {
  const RealtimeConfig c =
      from("realtime: {policy: fifo, priority: 20, cpus: [0, 1], lock_memory: true}");
  CHECK(c.policy == SchedPolicy::kFifo);
  CHECK(c.priority == 20);
  CHECK(c.cpus == std::vector<int>{0, 1});
  CHECK(c.lock_memory);
  CHECK(c.to_flags() == std::vector<std::string>{"--rt-policy", "fifo", "--rt-priority", "20",
                                                 "--rt-cpus", "0,1", "--rt-lock-memory"});
  CHECK(from("realtime: {cpus: \"1\"}").cpus == std::vector<int>{1});
  CHECK(from("other: 1").is_default());
  CHECK(from("realtime: {policy: batch}").to_flags() ==
        std::vector<std::string>{"--rt-policy", "batch"});
  // The CPU latency request: absent means none (and says nothing), 0 is a request.
  CHECK_FALSE(c.cpu_latency_us.has_value());
  CHECK(c.to_yaml() == "{policy: fifo, priority: 20, cpus: [0, 1], lock_memory: true}");
  const RealtimeConfig q = from("realtime: {cpu_latency_us: 0}");
  CHECK(q.cpu_latency_us == 0);  // a request of 0, not "none"
  CHECK_FALSE(q.is_default());
  CHECK(q.to_flags() == std::vector<std::string>{"--rt-cpu-latency-us", "0"});
  CHECK(q.to_yaml() ==
        "{policy: inherit, priority: 0, cpus: [], lock_memory: false, cpu_latency_us: 0}");
  // to_yaml reads back as the same setting (the emitted node configs rely on it).
  const RealtimeConfig back = from("realtime: " + q.to_yaml());
  CHECK(back.cpu_latency_us == 0);
  CHECK(back.to_flags() == q.to_flags());
}

TEST_CASE("realtime: bad values name the field, the line and what is allowed") {
  auto fails = [](const std::string& y, const std::string& part) {
    try {
      (void)from(y);
    } catch (const ConfigError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(part) != std::string::npos);
      return;
    }
    FAIL("no error for " << y);
  };
  fails("realtime: {policy: fast}", "allowed: inherit, other, batch, idle, fifo, rr");
  fails("realtime: {policy: fifo}", "out of range (allowed: 1..99)");
  fails("realtime: {policy: fifo, priority: 100}", "1..99");
  fails("realtime: {policy: other, priority: 5}", "a priority needs policy fifo or rr");
  fails("realtime: {policy: fifo, priority: high}", "'realtime.priority' has the wrong type");
  fails("x: 0\nrealtime: {policy: rr, prio: 3}", "test.yaml:2: unknown field 'realtime.prio'");
  fails("realtime: {cpus: \"0,x\"}", "not a comma-separated list");
  fails("realtime: {cpus: [-1]}", "cpu -1 out of range");
  fails("realtime: fifo", "must be a mapping");
  fails("realtime: {cpu_latency_us: -1}", "cpu_latency_us -1 out of range (allowed: 0..1000000");
  fails("realtime: {cpu_latency_us: 2000000}", "cpu_latency_us 2000000 out of range");
  fails("realtime: {cpu_latency_us: low}", "'realtime.cpu_latency_us' has the wrong type");
}

TEST_CASE("realtime: cpu_latency_us holds a PM QoS request while the process runs") {
  if (::access("/dev/cpu_dma_latency", F_OK) != 0) {
    WARN("SKIPPED: no /dev/cpu_dma_latency here (a kernel without PM QoS, or a container)");
    return;
  }
  if (!root()) {
    // /dev/cpu_dma_latency is root's (0600): not permitted is reported, not thrown.
    RealtimeConfig c;
    c.cpu_latency_us = 0;
    const std::string line = apply_realtime(c);
    INFO(line);
    CHECK(line.find("CPU idle latency 0 us NOT applied") != std::string::npos);
    return;
  }
  // Reading the device gives the value in force, the lowest request held (binary int32).
  auto in_force = [] {
    std::ifstream f("/dev/cpu_dma_latency", std::ios::binary);
    std::int32_t v = -1;
    f.read(reinterpret_cast<char*>(&v), sizeof v);
    REQUIRE(f.gcount() == static_cast<std::streamsize>(sizeof v));
    return v;
  };
  const std::int32_t before = in_force();
  if (before <= 7) {
    WARN("SKIPPED: another request of " << before << " us is held: 7 us would not show");
    return;
  }
  RealtimeConfig c;
  c.cpu_latency_us = 7;
  const std::string line = apply_realtime(c);
  INFO(line);
  CHECK(line.find("CPU idle latency 7 us (/dev/cpu_dma_latency") != std::string::npos);
  CHECK(in_force() == 7);  // held after apply_realtime returned: the descriptor stays open
}

TEST_CASE("realtime: NodeCli takes the config's realtime and lets --rt-* flags override it") {
  const std::string path = "test_realtime_config.yaml";
  {
    std::ofstream f(path);
    f << "realtime: {policy: rr, priority: 7, cpus: [0]}\n";
  }
  auto run = [&](std::vector<std::string> args) {
    NodeCli cli("digitus-test", "test");
    std::vector<char*> argv;
    args.insert(args.begin(), "digitus-test");
    args.insert(args.end(), {"--dds", "fake", "--config", path});
    for (auto& a : args) argv.push_back(a.data());
    RealtimeConfig seen;
    seen.priority = -5;
    // The body runs on a thread of its own so that applying the setting leaves the test's
    // main thread as it was.
    int rc = -1;
    std::thread t([&] {
      rc = cli.run(static_cast<int>(argv.size()), argv.data(), [&](const NodeContext& ctx) {
        seen = ctx.realtime;
        return 0;
      });
    });
    t.join();
    return std::make_pair(rc, seen);
  };
  auto [rc1, file_only] = run({});
  CHECK(rc1 == 0);
  CHECK(file_only.policy == SchedPolicy::kRr);
  CHECK(file_only.priority == 7);
  CHECK(file_only.cpus == std::vector<int>{0});
  auto [rc2, flags] = run({"--rt-policy", "batch"});
  CHECK(rc2 == 0);
  CHECK(flags.policy == SchedPolicy::kBatch);
  CHECK(flags.priority == 0);  // a new policy does not keep the file's priority
  CHECK(flags.cpus == std::vector<int>{0});
  auto [rc3, bad] = run({"--rt-policy", "fifo"});
  CHECK(rc3 == 2);  // fifo without a priority: a usage error, exit code 2
  // 500 us: above the 7 us the PM QoS test below asks for, so it still sees its own.
  auto [rc4, latency] = run({"--rt-cpu-latency-us", "500"});
  CHECK(rc4 == 0);
  CHECK(latency.cpu_latency_us == 500);
  CHECK(latency.policy == SchedPolicy::kRr);  // the file's, kept
  CHECK(run({"--rt-cpu-latency-us", "-3"}).first == 2);
  CHECK(run({"--rt-cpu-latency-us", "soon"}).first == 2);
  std::remove(path.c_str());
}

TEST_CASE("realtime: applied to a thread, inherited by the threads it creates") {
  // SCHED_BATCH is permitted to every user; SCHED_FIFO only with privilege (root here).
  const bool privileged = root();
  RealtimeConfig c;
  c.policy = privileged ? SchedPolicy::kFifo : SchedPolicy::kBatch;
  c.priority = privileged ? 11 : 0;
  c.cpus = {0};
  std::string line;
  int own_policy = -1, child_policy = -1, child_priority = -1;
  bool child_on_cpu0_only = false;
  std::thread t([&] {
    line = apply_realtime(c);
    own_policy = ::sched_getscheduler(0);
    std::thread child([&] {  // created after: like the vendor's threads after the participant
      child_policy = ::sched_getscheduler(0);
      struct sched_param sp {};
      ::sched_getparam(0, &sp);
      child_priority = sp.sched_priority;
      cpu_set_t set;
      CPU_ZERO(&set);
      ::sched_getaffinity(0, sizeof set, &set);
      child_on_cpu0_only = CPU_ISSET(0, &set) && CPU_COUNT(&set) == 1;
    });
    child.join();
  });
  t.join();
  INFO(line);
  CHECK(own_policy == (privileged ? SCHED_FIFO : SCHED_BATCH));
  CHECK(child_policy == own_policy);
  CHECK(child_priority == (privileged ? 11 : 0));
  CHECK(child_on_cpu0_only);
  CHECK(line.find(privileged ? "SCHED_FIFO priority 11" : "SCHED_BATCH") != std::string::npos);
  CHECK(line.find("NOT applied") == std::string::npos);
}

TEST_CASE("realtime: a setting that is not permitted is reported in the line, not thrown") {
  if (root()) {
    // Privilege dropped on this thread only is not possible; check the report instead with a
    // CPU that does not exist (affinity fails for everyone).
    RealtimeConfig c;
    c.cpus = {CPU_SETSIZE - 1};
    std::string line;
    std::thread t([&] { line = apply_realtime(c); });
    t.join();
    INFO(line);
    CHECK(line.find("NOT applied") != std::string::npos);
    return;
  }
  RealtimeConfig c;
  c.policy = SchedPolicy::kFifo;
  c.priority = 20;
  std::string line;
  std::thread t([&] { line = apply_realtime(c); });
  t.join();
  INFO(line);
  CHECK(line.find("NOT applied") != std::string::npos);
  CHECK(line.find("RLIMIT_RTPRIO") != std::string::npos);
}

TEST_CASE("realtime: the default changes nothing and says nothing") {
  CHECK(apply_realtime(RealtimeConfig{}).empty());
}

TEST_CASE("realtime: the kernel's preemption model, from debugfs, the boot line or uname") {
  using digitus::node::parse_kernel_preemption;
  // debugfs names the current mode in parentheses; it wins over the boot line.
  auto k = parse_kernel_preemption("none voluntary (full) lazy\n", "quiet preempt=none",
                                   "#1 SMP PREEMPT_DYNAMIC Tue Jan  1 00:00:00 UTC 1980");
  CHECK(k.model == "full");
  CHECK(k.source == "/sys/kernel/debug/sched/preempt");
  CHECK_FALSE(k.delays_realtime());
  // A dynamic kernel without debugfs: the boot parameter (this project's CI machine's line).
  k = parse_kernel_preemption("", "console=ttyS0 quiet preempt=none sched_delay_zero=0",
                              "#1 SMP PREEMPT_DYNAMIC Tue Jan  1 00:00:00 UTC 1980");
  CHECK(k.model == "none");
  CHECK(k.source == "/proc/cmdline preempt=none");
  CHECK(k.delays_realtime());
  k = parse_kernel_preemption("", "ro preempt=voluntary", "#1 SMP PREEMPT_DYNAMIC");
  CHECK(k.model == "voluntary");
  CHECK(k.delays_realtime());
  // Unknown value or none given: the build's default, from its config when there is one.
  CHECK(parse_kernel_preemption("", "ro preempt=fast", "#1 SMP PREEMPT_DYNAMIC").model.empty());
  CHECK(parse_kernel_preemption("", "ro quiet", "#1 SMP PREEMPT_DYNAMIC").model.empty());
  // Debian 12's stock kernel: dynamic, built voluntary (/boot/config-6.1.0-*-amd64).
  const std::string debian =
      "CONFIG_PREEMPT_BUILD=y\nCONFIG_PREEMPT_VOLUNTARY=y\n# CONFIG_PREEMPT is not set\n"
      "CONFIG_PREEMPT_COUNT=y\nCONFIG_PREEMPT_DYNAMIC=y\n";
  k = parse_kernel_preemption("", "ro quiet", "#1 SMP PREEMPT_DYNAMIC Debian 6.1.119-1", debian);
  CHECK(k.model == "voluntary");
  CHECK(k.source == "kernel config (the build's default)");
  CHECK(k.delays_realtime());
  // ... where the boot parameter still wins, and debugfs over both.
  CHECK(parse_kernel_preemption("", "ro preempt=full", "#1 SMP PREEMPT_DYNAMIC", debian).model ==
        "full");
  CHECK(parse_kernel_preemption("none (voluntary) full", "preempt=full", "#1 SMP PREEMPT_DYNAMIC",
                                debian)
            .model == "voluntary");
  // Fixed models: PREEMPT_RT (by name or config), PREEMPT (full); neither word and no config:
  // none or voluntary, not told apart.
  CHECK(parse_kernel_preemption("", "preempt=none", "#1 SMP PREEMPT_RT Mon").model == "rt");
  CHECK(parse_kernel_preemption("", "", "#1 SMP Mon", "CONFIG_PREEMPT=y\nCONFIG_PREEMPT_RT=y\n")
            .model == "rt");
  CHECK(parse_kernel_preemption("", "", "#1 SMP PREEMPT Mon").model == "full");
  CHECK(parse_kernel_preemption("", "", "#1 SMP Mon", "CONFIG_PREEMPT_NONE=y\n").model == "none");
  const auto plain = parse_kernel_preemption("", "", "#1 SMP Debian 6.1.0");
  CHECK(plain.model.empty());
  CHECK_FALSE(plain.delays_realtime());
  // A word that only starts like one is not it.
  CHECK(parse_kernel_preemption("", "", "#1 SMP PREEMPTIVE").model.empty());
}
