// digitus-intent-probe: watches intent/grasp for the failover / runtime-swap tests. It prints
// "OWNER <source>" whenever the writer it receives from changes, "READY <source>" once a
// source has delivered --hold samples, and at the end every switch with its gap (time
// between the last sample of the old owner and the first of the new one, at the receiver),
// the steady-state largest gap, and the EMG-to-intent latency (now - stamp_ns).
// Exit 0 only when the owners appeared exactly in the --expect order, each switch gap is at
// most --max-switch-gap-ms, and no earlier owner came back.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "digitus/bus/participant.hpp"
#include "digitus/node/runtime.hpp"

namespace {
struct Event {
  std::uint64_t recv_ns;
  std::uint64_t stamp_ns;
  std::string source;
};
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');) out.push_back(x);
  return out;
}
double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}
}  // namespace

int main(int argc, char** argv) {
  digitus::node::NodeCli cli("digitus-intent-probe", "Watches intent/grasp ownership changes");
  std::string expect;
  int hold = 5;
  double after_s = 1.0, timeout_s = 30.0, max_gap_ms = 1000.0, deadline_ms = -1.0;
  auto& app = cli.app();
  app.add_option("--expect", expect, "Owners in the order they must appear (a,b,...)")->required();
  app.add_option("--hold", hold, "Samples a source must deliver to count as READY");
  app.add_option("--after-s", after_s, "Keep watching this long after the last owner is READY");
  app.add_option("--timeout-s", timeout_s, "Give up after this long");
  app.add_option("--max-switch-gap-ms", max_gap_ms, "Largest allowed gap at an owner switch");
  app.add_option("--deadline-ms", deadline_ms,
                 "Requested deadline on intent/grasp in ms (0 = none; default the topic "
                 "table's, 150 ms)");
  return cli.run(argc, argv, [&](const digitus::node::NodeContext& ctx) {
    const auto want = split(expect);
    std::mutex m;
    std::vector<Event> events;
    digitus::bus::Participant p(ctx.bus);
    digitus::bus::ReaderOptions<digitus::bus::GraspIntent> o;
    // Fast DDS hands exclusive ownership over at the owner's missed deadline (docs/bus.md):
    // the topic table's deadline is what every reader of intent/grasp requests.
    digitus::bus::Qos q = digitus::bus::topic_info(digitus::bus::TypeId::kGraspIntent).qos;
    if (deadline_ms >= 0) q.deadline_ns = static_cast<std::int64_t>(deadline_ms * 1e6);
    o.qos = q;
    o.on_sample = [&](const digitus::bus::GraspIntent& g) {
      const auto t = digitus::node::now_ns();
      std::lock_guard<std::mutex> lock(m);
      events.push_back({t, g.stamp_ns, std::string(g.source.view())});
    };
    digitus::bus::Reader<digitus::bus::GraspIntent> reader(p, o);
    std::printf("LISTENING\n");
    std::fflush(stdout);
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t seen = 0, run_len = 0;
    std::string owner;
    std::vector<std::string> owners;
    bool done_at_set = false;
    auto done_at = t0;
    while (!ctx.stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      const auto now = std::chrono::steady_clock::now();
      {
        std::lock_guard<std::mutex> lock(m);
        for (; seen < events.size(); ++seen) {
          const auto& e = events[seen];
          if (e.source != owner) {
            owner = e.source;
            owners.push_back(owner);
            run_len = 0;
            std::printf("OWNER %s\n", owner.c_str());
          }
          if (++run_len == static_cast<std::size_t>(hold)) {
            std::printf("READY %s\n", owner.c_str());
            if (owners.size() >= want.size() && !done_at_set) {
              done_at_set = true;
              done_at = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                  std::chrono::duration<double>(after_s));
            }
          }
        }
      }
      std::fflush(stdout);
      if (done_at_set && now >= done_at) break;
      if (now - t0 > std::chrono::duration<double>(timeout_s)) {
        std::printf("TIMEOUT after %.1f s\n", timeout_s);
        break;
      }
    }
    std::lock_guard<std::mutex> lock(m);
    bool ok = owners == want;
    if (!ok) {
      std::printf("FAIL: owners seen:");
      for (const auto& s : owners) std::printf(" %s", s.c_str());
      std::printf("; expected %s\n", expect.c_str());
    }
    double steady_max = 0.0;
    std::vector<double> latency_us;
    for (std::size_t i = 0; i < events.size(); ++i) {
      latency_us.push_back(static_cast<double>(events[i].recv_ns - events[i].stamp_ns) * 1e-3);
      if (i == 0) continue;
      const double gap = static_cast<double>(events[i].recv_ns - events[i - 1].recv_ns) * 1e-6;
      if (events[i].source != events[i - 1].source) {
        std::printf("switch %s -> %s: gap %.1f ms (limit %.0f)\n", events[i - 1].source.c_str(),
                    events[i].source.c_str(), gap, max_gap_ms);
        if (gap > max_gap_ms) ok = false;
      } else {
        steady_max = std::max(steady_max, gap);
      }
    }
    std::printf("samples %zu, steady-state largest gap %.1f ms\n", events.size(), steady_max);
    std::printf("emg-to-intent latency p50 %.0f us, p99 %.0f us (n %zu)\n", pct(latency_us, 0.5),
                pct(latency_us, 0.99), latency_us.size());
    std::printf("%s\n", ok ? "PASS" : "FAIL");
    return ok ? 0 : 1;
  });
}
