// The supervisor against stand-in processes: log prefixes and files, restart policies,
// start order, the SIGTERM -> SIGKILL path, and no process left behind.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <catch2/catch.hpp>

#include "digitus/launch/supervisor.hpp"

using namespace digitus::launch;

namespace {

struct Run {
  std::vector<std::string> lines;
  std::vector<NodeReport> reports;
  int rc = -1;
  std::string dir;
  bool has(const std::string& s) const {
    for (const auto& l : lines) {
      if (l.find(s) != std::string::npos) return true;
    }
    return false;
  }
  std::size_t index_of(const std::string& s) const {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].find(s) != std::string::npos) return i;
    }
    return lines.size();
  }
};

std::string scratch(const std::string& name) {
  const std::string d = std::string(DIGITUS_BINARY_DIR) + "/tests/launch/scratch-" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

Run run_manifest(const std::string& name, const std::string& yaml, double duration_s) {
  Run r;
  r.dir = scratch(name);
  Manifest m = parse_manifest(yaml, name + ".yaml", {{"DIR", r.dir}});
  SupervisorOptions o;
  o.duration_s = duration_s;
  o.log_dir = r.dir + "/logs";
  std::mutex mu;
  o.sink = [&](const std::string& l) {
    std::lock_guard<std::mutex> lk(mu);
    r.lines.push_back(l);
  };
  Supervisor s(m, o);
  std::atomic<bool> stop{false};
  r.rc = s.run(stop);
  r.reports = s.reports();
  return r;
}

bool alive(pid_t pid) { return ::kill(pid, 0) == 0 || errno != ESRCH; }

pid_t read_pid(const std::string& path) {
  std::ifstream in(path);
  pid_t p = -1;
  in >> p;
  return p;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("supervisor: output is prefixed and logged per node, and SIGTERM ends long runners") {
  const Run r = run_manifest("logs", R"(
bin_dirs: [/nonexistent]
nodes:
  - name: talker
    executable: sh
    args: [-c, "echo hello; echo oops >&2; echo $$ > ${DIR}/talker.pid; exec sleep 30"]
    bus_args: false
)", 0.6);
  CHECK(r.rc == 0);
  CHECK(r.has("[talker] hello"));
  CHECK(r.has("[talker] oops"));
  const std::string log = slurp(r.dir + "/logs/talker.log");
  CHECK_THAT(log, Catch::Contains("hello") && Catch::Contains("oops") &&
                      Catch::Contains("killed by signal 15"));
  REQUIRE(r.reports.size() == 1);
  CHECK(r.reports[0].last_signal == SIGTERM);
  CHECK_FALSE(r.reports[0].killed);
  const pid_t pid = read_pid(r.dir + "/talker.pid");
  REQUIRE(pid > 0);
  CHECK_FALSE(alive(pid));
}

TEST_CASE("supervisor: on-failure restarts a crashing node up to max_restarts, then fails") {
  const Run r = run_manifest("crash", R"(
nodes:
  - name: crasher
    executable: sh
    args: [-c, "echo crashing; exit 3"]
    bus_args: false
    restart: on-failure
    max_restarts: 2
    backoff_s: 0.05
  - name: fine
    executable: sh
    args: [-c, "exit 0"]
    bus_args: false
    restart: on-failure
)", 10.0);
  REQUIRE(r.reports.size() == 2);
  CHECK(r.reports[0].starts == 3);
  CHECK(r.reports[0].restarts == 2);
  CHECK(r.reports[0].failed);
  CHECK(r.reports[0].last_exit_code == 3);
  CHECK(r.reports[1].starts == 1);  // exit 0 is not a failure
  CHECK_FALSE(r.reports[1].failed);
  CHECK(r.rc == 1);
  CHECK(r.has("every node has ended"));  // ends before the 10 s duration
}

TEST_CASE("supervisor: 'always' restarts clean exits too, 'never' does not restart") {
  const Run r = run_manifest("always", R"(
nodes:
  - {name: a, executable: sh, args: [-c, "exit 0"], bus_args: false, restart: always,
     max_restarts: 3, backoff_s: 0.01}
  - {name: n, executable: sh, args: [-c, "exit 4"], bus_args: false, restart: never}
)", 10.0);
  CHECK(r.reports[0].starts == 4);
  CHECK_FALSE(r.reports[0].failed);
  CHECK(r.reports[1].starts == 1);
  CHECK(r.reports[1].failed);
}

TEST_CASE("supervisor: a node ignoring SIGTERM is killed after the grace period, with its group") {
  const Run r = run_manifest("stubborn", R"(
grace_s: 0.3
nodes:
  - name: stubborn
    executable: sh
    args: [-c, "trap '' TERM; sleep 30 & echo $! > ${DIR}/child.pid; echo $$ > ${DIR}/sh.pid; while :; do sleep 0.05; done"]
    bus_args: false
)", 0.5);
  REQUIRE(r.reports.size() == 1);
  CHECK(r.reports[0].killed);
  CHECK(r.reports[0].last_signal == SIGKILL);
  CHECK(r.has("ignored SIGTERM"));
  const pid_t sh = read_pid(r.dir + "/sh.pid"), child = read_pid(r.dir + "/child.pid");
  REQUIRE(sh > 0);
  REQUIRE(child > 0);
  CHECK_FALSE(alive(sh));
  CHECK_FALSE(alive(child));  // the grandchild went with the group and was reaped
}

TEST_CASE("supervisor: depends_on waits for the ready line, bad executables fail clearly") {
  const Run r = run_manifest("order", R"(
nodes:
  - name: second
    executable: sh
    args: [-c, "echo second-up; exec sleep 30"]
    bus_args: false
    depends_on: [first]
  - name: first
    executable: sh
    args: [-c, "sleep 0.3; echo READY now; exec sleep 30"]
    bus_args: false
    ready_log: READY
  - name: missing
    executable: no-such-program-digitus
    bus_args: false
    restart: always
)", 1.5);
  const std::size_t ready = r.index_of("[first] READY now");
  const std::size_t started = r.index_of("started second");
  CHECK(ready < r.lines.size());
  CHECK(started < r.lines.size());
  CHECK(ready < started);
  CHECK(r.has("[second] second-up"));
  REQUIRE(r.reports.size() == 3);
  CHECK(r.reports[2].name == "missing");
  CHECK(r.reports[2].failed);
  CHECK(r.reports[2].starts == 1);  // an exec error is never retried
  CHECK_THAT(r.reports[2].note, Catch::Contains("cannot execute 'no-such-program-digitus'"));
  CHECK(r.rc == 1);
}

TEST_CASE("supervisor: a ready line that never comes stops the run") {
  const Run r = run_manifest("noready", R"(
nodes:
  - {name: mute, executable: sleep, args: ["30"], bus_args: false, ready_log: READY,
     ready_timeout_s: 0.3}
  - {name: after, executable: sleep, args: ["30"], bus_args: false, depends_on: [mute]}
)", 10.0);
  CHECK(r.rc == 1);
  CHECK(r.reports[0].failed);
  CHECK(r.reports[1].starts == 0);
}

TEST_CASE("supervisor: bus flags go to bus nodes: node > board > --dds > manifest") {
  Manifest m = parse_manifest(R"(
dds: cyclonedds
domain: 5
boards:
  hand: {dds_profile: "p-{vendor}.xml", dds: fastdds}
nodes:
  - {name: a, executable: /bin/x, args: [--k, v]}
  - {name: b, executable: /bin/x, board: hand}
  - {name: c, executable: /bin/x, board: hand, dds: cyclonedds}
  - {name: d, executable: /bin/x, bus_args: false}
)", "m.yaml");
  SupervisorOptions o;
  o.domain = 170;
  Supervisor s(m, o);
  using V = std::vector<std::string>;
  CHECK(s.command_line(m.nodes[0]) == V{"/bin/x", "--k", "v", "--dds", "cyclonedds", "--domain", "170"});
  CHECK(s.command_line(m.nodes[1]) ==
        V{"/bin/x", "--dds", "fastdds", "--domain", "170", "--dds-profile", "p-{vendor}.xml"});
  CHECK(s.command_line(m.nodes[2])[2] == "cyclonedds");
  CHECK(s.command_line(m.nodes[3]) == V{"/bin/x"});
}

TEST_CASE("supervisor: the stop flag ends the run promptly") {
  const std::string dir = scratch("stopflag");
  Manifest m = parse_manifest("nodes:\n  - {name: s, executable: sleep, args: [\"30\"], bus_args: false}\n",
                              "m.yaml");
  SupervisorOptions o;
  o.log_dir = dir;
  o.sink = [](const std::string&) {};
  Supervisor s(m, o);
  std::atomic<bool> stop{false};
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop = true;
  });
  const int rc = s.run(stop);
  t.join();
  CHECK(rc == 0);
  CHECK(s.reports()[0].last_signal == SIGTERM);
}

TEST_CASE("supervisor: a node with ends_run ends the run when it exits") {
  const Run r = run_manifest("endsrun", R"(
nodes:
  - {name: server, executable: sleep, args: ["30"], bus_args: false}
  - {name: experiment, executable: sh, args: [-c, "sleep 0.2; exit 0"], bus_args: false,
     ends_run: true, depends_on: [server]}
)", 20.0);
  CHECK(r.rc == 0);
  CHECK(r.has("experiment ends the run"));
  CHECK_FALSE(r.has("duration of"));
  CHECK(r.reports[0].last_signal == SIGTERM);  // the server was stopped, not left running
}

TEST_CASE("supervisor: dependents of a oneshot node wait for its clean exit") {
  const Run r = run_manifest("oneshot", R"(
nodes:
  - {name: user, executable: sh, args: [-c, "cat ${DIR}/made.txt"], bus_args: false,
     depends_on: [maker]}
  - {name: maker, executable: sh, args: [-c, "sleep 0.3; echo data > ${DIR}/made.txt"],
     bus_args: false, oneshot: true}
  - {name: broken, executable: sh, args: [-c, "exit 1"], bus_args: false, oneshot: true,
     restart: always}
  - {name: never, executable: sh, args: [-c, "exit 0"], bus_args: false, depends_on: [broken]}
)", 10.0);
  CHECK(r.has("[user] data"));  // started after the file was written
  CHECK(r.reports[0].name == "maker");
  CHECK(r.reports[2].name == "broken");
  CHECK(r.reports[2].starts == 1);  // a oneshot is never restarted
  CHECK(r.reports[3].starts == 0);
  CHECK_THAT(r.reports[3].note, Catch::Contains("dependency failed"));
}

TEST_CASE("supervisor: CPU time of each node comes from its rusage") {
  // A busy loop of known length burns CPU; a sleeper burns (almost) none.
  const Run r = run_manifest("cpu", R"(
nodes:
  - {name: busy, executable: sh, args: [-c, "i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done"],
     bus_args: false}
  - {name: idle, executable: sleep, args: ["0.3"], bus_args: false}
)", 20.0);
  CHECK(r.reports[0].cpu_s > 0.01);
  CHECK(r.reports[1].cpu_s < r.reports[0].cpu_s);
  CHECK(r.reports[0].alive_s >= r.reports[0].cpu_s * 0.5);
}
