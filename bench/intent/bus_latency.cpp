#include "bus_latency.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include "digitus/common/error.hpp"
#include "digitus/intent/grasp_map.hpp"
#include "digitus/node/emg_source.hpp"
#include "digitus/node/intent_node.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::bench {

namespace {
bus::ParticipantConfig bus_config(const std::string& vendor, int domain, const char* name) {
  bus::ParticipantConfig c;
  c.vendor = bus::parse_vendor(vendor);
  c.domain_id = domain;
  c.name = name;
  c.validate();
  return c;
}

// The child: an IntentNode until SIGTERM (the runtime's stop flag) or 60 s.
[[noreturn]] void run_child(const nlohmann::json& model, const std::string& vendor, int domain) {
  int rc = 0;
  try {
    static std::atomic<bool> stop{false};
    std::signal(SIGTERM, [](int) { stop.store(true); });
    bus::Participant p(bus_config(vendor, domain, "bench_intent_node"));
    node::IntentNodeConfig cfg;
    cfg.source = "bench";
    node::IntentNode n(p, intent::intent_model_from_json(model), intent::GraspMap::uci_default(),
                       cfg);
    std::thread guard([] {
      for (int i = 0; i < 600 && !stop.load(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      stop.store(true);
    });
    rc = n.run(stop);
    guard.join();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench intent child: %s\n", e.what());
    rc = 2;
  }
  std::fflush(stderr);
  _exit(rc);
}

// The player: EMG frames out, GraspIntent latencies in; writes them to fd and exits.
[[noreturn]] void run_player(const intent::Recording& stream, const std::string& vendor, int domain,
                             double seconds, int fd) {
  int rc = 0;
  try {
    bus::Participant p(bus_config(vendor, domain, "bench_intent_player"));
    std::mutex m;
    std::vector<double> lat;
    lat.reserve(4096);
    bus::ReaderOptions<bus::GraspIntent> ro;
    ro.on_sample = [&](const bus::GraspIntent& g) {
      const double us = static_cast<double>(node::now_ns() - g.stamp_ns) * 1e-3;
      std::lock_guard<std::mutex> lock(m);
      lat.push_back(us);
    };
    bus::Reader<bus::GraspIntent> reader(p, ro);
    node::EmgSourceConfig sc;
    sc.frame_samples = 10;  // divides the 50-sample increment: a window ends with a frame
    sc.rate_hz = 1000.0;
    node::EmgSource src(p, stream, sc);
    node::StopFlag stop{false};
    std::thread player([&] { (void)src.run(stop, 0.0); });
    // Warm-up: play until the first intent arrives (discovery both ways), then measure.
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (!lat.empty()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    {
      std::lock_guard<std::mutex> lock(m);
      lat.clear();
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    stop.store(true);
    player.join();
    std::lock_guard<std::mutex> lock(m);
    const auto* bytes = reinterpret_cast<const char*>(lat.data());
    std::size_t left = lat.size() * sizeof(double);
    while (left > 0) {
      const ssize_t w = write(fd, bytes, left);
      if (w <= 0) break;
      bytes += w;
      left -= static_cast<std::size_t>(w);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench intent player: %s\n", e.what());
    rc = 2;
  }
  close(fd);
  std::fflush(stderr);
  _exit(rc);
}
}  // namespace

// Both ends run in forked children so that this process never holds a DDS participant and
// stays safe to fork for the next classifier.
BusLatencyResult measure_bus_latency(const nlohmann::json& model, const intent::Recording& stream,
                                     const std::string& vendor, int domain, double seconds) {
  (void)bus_config(vendor, domain, "check");  // a bad vendor/domain fails here, not in a child
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t node_pid = fork();
  if (node_pid < 0) throw Error("bench: fork failed");
  if (node_pid == 0) run_child(model, vendor, domain);
  int fds[2];
  if (pipe(fds) != 0) throw Error("bench: pipe failed");
  const pid_t player_pid = fork();
  if (player_pid < 0) throw Error("bench: fork failed");
  if (player_pid == 0) {
    close(fds[0]);
    run_player(stream, vendor, domain, seconds, fds[1]);
  }
  close(fds[1]);
  BusLatencyResult out;
  double v = 0.0;
  while (read(fds[0], &v, sizeof v) == static_cast<ssize_t>(sizeof v)) out.latency_us.push_back(v);
  close(fds[0]);
  int status = 0;
  waitpid(player_pid, &status, 0);
  kill(node_pid, SIGTERM);
  waitpid(node_pid, &status, 0);
  return out;
}

}  // namespace digitus::bench
