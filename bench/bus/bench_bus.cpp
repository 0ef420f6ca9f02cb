// digitus-bench-bus: round-trip latency of a FingerState and of a 64-sample TrajectoryWindow
// ping-pong between two processes, for Fast DDS, Cyclone DDS and both cross-vendor paths,
// next to a raw UDP loopback ping-pong measured in the same run (the floor).
// Both ends reply from the reader callback (the bus's lowest-latency path, DDS-NOTES.md).
// It prints figures; it asserts nothing.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/mman.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "digitus/bench/harness.hpp"
#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"

extern char** environ;
namespace bus = digitus::bus;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Options {
  int round_trips = 10000;
  int warmup = 500;
  int base_domain = 90;
  bool json = false;
  int rt_priority = 0;
  /// DDS Security (docs/security.md): digitus-pki output with identities bench_ping and
  /// bench_pong (role bench); "" = off.
  std::string security;
  // child roles
  std::string pong_vendor;
  std::string msg = "finger_state";
  int domain = 0;
  int udp_port = 0;
};

constexpr std::size_t kUdpFingerBytes = 64;   // FingerState in XCDR1 with encapsulation: 60 B
constexpr std::size_t kUdpWindowBytes = 560;  // TrajectoryWindow with 64 set points: ~556 B

// SCHED_FIFO for this process (children inherit it through posix_spawn). Degrades with a log
// line when not permitted (non-root: `ulimit -r` is 0, DDS-NOTES.md "Real time").
std::string enable_rt(int priority) {
  if (priority <= 0) return "off";
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr, "digitus-bench-bus: SCHED_FIFO %d not permitted (%s): normal scheduling\n",
                 priority, std::strerror(errno));
    return "not permitted";
  }
  (void)mlockall(MCL_CURRENT | MCL_FUTURE);
  return "SCHED_FIFO " + std::to_string(priority);
}

pid_t spawn_self(const std::vector<std::string>& args) {
  std::vector<std::string> all{"/proc/self/exe"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), environ) != 0)
    throw digitus::Error("cannot spawn the pong process");
  return pid;
}
void stop_child(pid_t pid) {
  kill(pid, SIGTERM);
  for (int i = 0; i < 300; ++i) {
    if (waitpid(pid, nullptr, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

// ---- UDP ----------------------------------------------------------------------------------
int udp_pong(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return 1;
  char buf[2048];
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = recvfrom(fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n > 0)
      (void)sendto(fd, buf, static_cast<std::size_t>(n), 0, reinterpret_cast<sockaddr*>(&from),
                   len);
  }
}

int free_udp_port() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

std::vector<double> udp_ping(const Options& o, std::size_t bytes) {
  const int port = free_udp_port();
  const pid_t child = spawn_self({"--udp-pong", std::to_string(port)});
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  timeval tv{0, 100000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::vector<char> buf(bytes, 'x'), in(2048);
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(o.round_trips));
  int done = 0, misses = 0;
  while (done < o.round_trips + o.warmup && misses < 200) {
    const auto t0 = Clock::now();
    sendto(fd, buf.data(), bytes, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    if (recv(fd, in.data(), in.size(), 0) <= 0) {
      ++misses;  // the pong is not bound yet, or a datagram was lost
      continue;
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (done++ >= o.warmup) rtt.push_back(us);
  }
  close(fd);
  stop_child(child);
  return rtt;
}

// ---- DDS ----------------------------------------------------------------------------------
template <class T>
T make_msg() {
  T m{};
  if constexpr (std::is_same_v<T, bus::TrajectoryWindow>) {
    m.setpoints_deg.size = bus::kMaxWindow;
    for (std::size_t i = 0; i < bus::kMaxWindow; ++i)
      m.setpoints_deg[i] = 0.5 * static_cast<double>(i);
    m.dt = 0.01;
  } else {
    m.position_deg = 12.5;
  }
  m.finger = 1;
  return m;
}

bus::Qos bench_qos(bus::TypeId t) {
  bus::Qos q = bus::topic_info(t).qos;  // the production QoS, minus the deadline timers
  q.deadline_ns = bus::kInfinite;
  return q;
}

bus::ParticipantConfig config(bus::Vendor v, int domain, const Options& o, const char* side) {
  bus::ParticipantConfig c;
  c.apply_environment();
  c.vendor = v;
  c.domain_id = domain;
  c.name = "digitus-bench-bus";
  if (!o.security.empty()) c.security = o.security + "/" + side;
  return c;
}

template <class T>
int dds_pong(const Options& o) {
  bus::Participant p(config(bus::parse_vendor(o.pong_vendor), o.domain, o, "bench_pong"));
  const bus::TypeId t = bus::TypeOf<T>::kId;
  bus::Writer<T> w(p, bus::WriterOptions{bench_qos(t), "bench/" + o.msg + "/pong", {}});
  bus::ReaderOptions<T> ro;
  ro.qos = bench_qos(t);
  ro.topic = "bench/" + o.msg + "/ping";
  ro.on_sample = [&w](const T& m) { (void)w.write(m); };  // reply from the DDS thread
  bus::Reader<T> r(p, ro);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

template <class T>
std::vector<double> dds_ping(const Options& o, bus::Vendor ping, bus::Vendor pong, int domain,
                             const std::string& msg, std::string& note) {
  std::vector<std::string> args = {"--pong", bus::to_string(pong), "--msg", msg, "--domain",
                                   std::to_string(domain)};
  if (!o.security.empty()) args.insert(args.end(), {"--security", o.security});
  const pid_t child = spawn_self(args);
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(o.round_trips));
  {
    bus::Participant p(config(ping, domain, o, "bench_ping"));
    const bus::TypeId t = bus::TypeOf<T>::kId;
    bus::Writer<T> w(p, bus::WriterOptions{bench_qos(t), "bench/" + msg + "/ping", {}});
    std::mutex mutex;
    bus::Trigger trigger;
    T out = make_msg<T>();
    Clock::time_point sent;
    int done = 0, lost = 0;
    const int total = o.round_trips + o.warmup;
    auto send_next = [&] {  // under mutex
      ++out.seq;
      sent = Clock::now();
      (void)w.write(out);
    };
    bus::ReaderOptions<T> ro;
    ro.qos = bench_qos(t);
    ro.topic = "bench/" + msg + "/pong";
    ro.on_sample = [&](const T& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (m.seq != out.seq || done >= total) return;  // a late duplicate after a resend
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - sent).count();
      if (done++ >= o.warmup) rtt.push_back(us);
      if (done < total)
        send_next();
      else
        trigger.notify();
    };
    bus::Reader<T> r(p, ro);
    const auto match_end = Clock::now() + std::chrono::seconds(15);
    while ((w.status().matched() == 0 || r.status().matched() == 0) && Clock::now() < match_end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (w.status().matched() == 0 || r.status().matched() == 0) {
      note = "no match within 15 s";
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // both directions settle
      {
        std::lock_guard<std::mutex> lock(mutex);
        send_next();
      }
      // Watchdog: best effort may lose a sample; resend after 200 ms without a reply.
      const auto end = Clock::now() + std::chrono::seconds(120);
      while (!g_stop && Clock::now() < end) {
        if (trigger.wait_for(std::chrono::milliseconds(200), [&] {
              std::lock_guard<std::mutex> lock(mutex);
              return done >= total;
            }))
          break;
        std::lock_guard<std::mutex> lock(mutex);
        if (Clock::now() - sent > std::chrono::milliseconds(200)) {
          ++lost;
          send_next();
        }
      }
      if (lost > 0) note = std::to_string(lost) + " resends after a lost sample";
    }
  }
  stop_child(child);
  return rtt;
}

nlohmann::json summary_json(const std::vector<double>& rtt, const std::string& note) {
  const auto s = digitus::bench::summarize(rtt);
  nlohmann::json j = {{"median_us", s.median}, {"p99_us", s.p99}, {"p999_us", s.p999},
                      {"mean_us", s.mean},     {"max_us", s.max}, {"n", s.n}};
  if (!note.empty()) j["note"] = note;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"digitus-bench-bus: DDS round-trip latency vs raw UDP, per vendor path"};
  Options o;
  app.add_option("--round-trips", o.round_trips, "measured round trips per path")
      ->check(CLI::PositiveNumber);
  app.add_option("--warmup", o.warmup, "round trips discarded first");
  app.add_option("--base-domain", o.base_domain, "first of 4 DDS domain ids used (0..229)");
  app.add_flag("--json", o.json, "print JSON (keys finger_state, trajectory_window)");
  app.add_option("--rt", o.rt_priority,
                 "run both ends under SCHED_FIFO at this priority (root only; 0 = off)");
  app.add_option("--security", o.security,
                 "DDS Security on every DDS path: a digitus-pki directory with identities "
                 "bench_ping and bench_pong (role bench), docs/security.md");
  app.add_option("--pong", o.pong_vendor, "(internal) run the echo side on this vendor");
  app.add_option("--msg", o.msg, "(internal) finger_state | trajectory_window");
  app.add_option("--domain", o.domain, "(internal) domain of the echo side");
  app.add_option("--udp-pong", o.udp_port, "(internal) run the UDP echo on this port");
  if (const int rc = digitus::parse_command_line(app, argc, argv, "digitus-bench-bus"); rc >= 0) return rc;
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  try {
    if (o.udp_port > 0) return udp_pong(o.udp_port);
    if (!o.pong_vendor.empty())
      return o.msg == "trajectory_window" ? dds_pong<bus::TrajectoryWindow>(o)
                                          : dds_pong<bus::FingerState>(o);
    if (o.base_domain < 0 || o.base_domain + 3 > bus::kMaxDomainId)
      throw digitus::ConfigError("--base-domain must be in 0..229");
    struct Path {
      const char* name;
      bus::Vendor ping, pong;
    };
    const Path paths[] = {
        {"fastdds", bus::Vendor::kFastDds, bus::Vendor::kFastDds},
        {"cyclonedds", bus::Vendor::kCycloneDds, bus::Vendor::kCycloneDds},
        {"fastdds_to_cyclonedds", bus::Vendor::kFastDds, bus::Vendor::kCycloneDds},
        {"cyclonedds_to_fastdds", bus::Vendor::kCycloneDds, bus::Vendor::kFastDds}};
    nlohmann::json out;
    out["scheduling"] = enable_rt(o.rt_priority);
    out["round_trips"] = o.round_trips;
    out["reply"] = "from the reader callback on both ends; best effort, keep last 1";
    for (const std::string msg : {"finger_state", "trajectory_window"}) {
      nlohmann::json& m = out[msg];
      const std::size_t bytes = msg == "finger_state" ? kUdpFingerBytes : kUdpWindowBytes;
      m["udp"] = summary_json(udp_ping(o, bytes), "payload " + std::to_string(bytes) + " B");
      int d = o.base_domain;
      for (const Path& path : paths) {
        const int domain = d++;
        if (!bus::vendor_available(path.ping) || !bus::vendor_available(path.pong)) {
          m[path.name] = {{"note", "vendor not built"}};
          continue;
        }
        std::string note;
        const auto rtt =
            msg == "finger_state"
                ? dds_ping<bus::FingerState>(o, path.ping, path.pong, domain, msg, note)
                : dds_ping<bus::TrajectoryWindow>(o, path.ping, path.pong, domain, msg, note);
        m[path.name] = summary_json(rtt, note);
        if (!o.json) std::fprintf(stderr, "%s %s done\n", msg.c_str(), path.name);
      }
    }
    if (o.json) {
      std::cout << out.dump(2) << std::endl;
    } else {
      std::printf("%-18s %-24s %10s %10s %10s\n", "message", "path", "median_us", "p99_us",
                  "p999_us");
      for (const std::string msg : {"finger_state", "trajectory_window"})
        for (auto it = out[msg].begin(); it != out[msg].end(); ++it)
          if (it->contains("median_us"))
            std::printf("%-18s %-24s %10.1f %10.1f %10.1f\n", msg.c_str(), it.key().c_str(),
                        (*it)["median_us"].get<double>(), (*it)["p99_us"].get<double>(),
                        (*it)["p999_us"].get<double>());
    }
    return 0;
  } catch (const digitus::Error& e) {
    std::fprintf(stderr, "digitus-bench-bus: error: %s\n", e.what());
    return 2;
  }
}
