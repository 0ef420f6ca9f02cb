// nfq_delay — holds every packet of one NFQUEUE queue for a fixed time, then lets it go: the
// added delay of the boards test's degraded link (tests/boards/run_boards.sh), where `tc netem`
// is not available (these kernels have no sch_netem; they have nfnetlink_queue).
//
//   iptables -A INPUT -i veth0 -j NFQUEUE --queue-num 0
//   nfq_delay --queue 0 --delay-ms 2
//
// Runs until SIGTERM/SIGINT, then prints what it did and exits 0. The packets keep their order
// (one delay for all: the release order is the arrival order). Verdicts may be given out of
// the kernel's order by packet id (libnetfilter_queue, nfq_set_verdict), so a held packet never
// blocks the queue. The queue fails open (NFQA_CFG_F_FAIL_OPEN): were it ever full, the kernel
// would pass packets undelayed rather than drop them; the maximum held is printed.
//
// API: libnetfilter_queue (Debian libnetfilter-queue-dev), the documented sequence nfq_open,
// nfq_create_queue, nfq_set_mode(NFQNL_COPY_META), nfq_fd + recv + nfq_handle_packet,
// nfq_set_verdict(id, NF_ACCEPT).
#include <arpa/inet.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "digitus/bench/harness.hpp"

extern "C" {
#include <libnetfilter_queue/libnetfilter_queue.h>
}

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::uint64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(t.tv_nsec);
}

struct Held {
  std::uint32_t id;
  std::uint64_t due_ns;
  std::uint64_t rx_ns;
};

struct State {
  std::uint64_t delay_ns = 0;
  std::deque<Held> held;
  std::size_t max_held = 0;
  std::uint64_t packets = 0;
};

int on_packet(nfq_q_handle*, nfgenmsg*, nfq_data* nfa, void* data) {
  auto* s = static_cast<State*>(data);
  const nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == nullptr) return 0;
  const std::uint64_t t = now_ns();
  s->held.push_back({ntohl(ph->packet_id), t + s->delay_ns, t});
  s->max_held = std::max(s->max_held, s->held.size());
  ++s->packets;
  return 0;
}

int usage(const char* why) {
  std::fprintf(stderr,
               "nfq_delay: %s\nusage: nfq_delay --queue N (0..65535) --delay-ms D (0 < D <= 1000)\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  long queue = -1;
  double delay_ms = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--queue" || a == "--delay-ms") && i + 1 < argc) {
      char* end = nullptr;
      const char* v = argv[++i];
      if (a == "--queue") {
        queue = std::strtol(v, &end, 10);
        if (*v == '\0' || *end != '\0' || queue < 0 || queue > 65535)
          return usage(("--queue " + std::string(v) + ": not a queue number").c_str());
      } else {
        delay_ms = std::strtod(v, &end);
        if (*v == '\0' || *end != '\0' || !(delay_ms > 0 && delay_ms <= 1000))
          return usage(("--delay-ms " + std::string(v) + ": not a delay in (0, 1000]").c_str());
      }
    } else {
      return usage(("unknown or incomplete argument '" + a + "'").c_str());
    }
  }
  if (queue < 0 || delay_ms < 0) return usage("--queue and --delay-ms are required");

  State st;
  st.delay_ns = static_cast<std::uint64_t>(std::llround(delay_ms * 1e6));
  nfq_handle* h = nfq_open();
  if (h == nullptr) {
    std::fprintf(stderr, "nfq_delay: nfq_open: %s (root and nfnetlink_queue needed)\n",
                 std::strerror(errno));
    return 1;
  }
  (void)nfq_bind_pf(h, AF_INET);  // a no-op on kernels >= 3.8; older ones need it
  nfq_q_handle* qh = nfq_create_queue(h, static_cast<std::uint16_t>(queue), &on_packet, &st);
  if (qh == nullptr) {
    std::fprintf(stderr, "nfq_delay: queue %ld: cannot bind (in use?): %s\n", queue,
                 std::strerror(errno));
    nfq_close(h);
    return 1;
  }
  if (nfq_set_mode(qh, NFQNL_COPY_META, 0) < 0 || nfq_set_queue_maxlen(qh, 16384) < 0 ||
      nfq_set_queue_flags(qh, NFQA_CFG_F_FAIL_OPEN, NFQA_CFG_F_FAIL_OPEN) < 0) {
    std::fprintf(stderr, "nfq_delay: queue %ld: configuring it failed: %s\n", queue,
                 std::strerror(errno));
    nfq_destroy_queue(qh);
    nfq_close(h);
    return 1;
  }
  (void)nfnl_rcvbufsiz(nfq_nfnlh(h), 4 << 20);  // bursts of a 100 Hz stack's packets
  // The release times are the delay: run above the stack's nodes (their FIFO 21..26).
  sched_param sp{};
  sp.sched_priority = 30;
  const bool rt = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  const int fd = nfq_fd(h);
  std::printf("nfq_delay: queue %ld, delay %.3f ms%s: ready\n", queue, delay_ms,
              rt ? ", SCHED_FIFO 30" : " (SCHED_FIFO not permitted: the release times may slip)");
  std::fflush(stdout);

  std::vector<double> applied_us;  // verdict time - arrival in this program
  applied_us.reserve(1 << 20);
  std::uint64_t overruns = 0, verdict_errors = 0;
  alignas(8) static char buf[1 << 16];
  while (g_stop == 0) {
    std::uint64_t t = now_ns();
    while (!st.held.empty() && st.held.front().due_ns <= t) {
      const Held p = st.held.front();
      st.held.pop_front();
      if (nfq_set_verdict(qh, p.id, NF_ACCEPT, 0, nullptr) < 0) ++verdict_errors;
      if (applied_us.size() < applied_us.capacity())
        applied_us.push_back(static_cast<double>(t - p.rx_ns) * 1e-3);
      t = now_ns();
    }
    timespec to{};
    timespec* top = nullptr;
    if (!st.held.empty()) {
      const std::uint64_t wait = st.held.front().due_ns - t;
      to.tv_sec = static_cast<time_t>(wait / 1'000'000'000ULL);
      to.tv_nsec = static_cast<long>(wait % 1'000'000'000ULL);
      top = &to;
    }
    pollfd pf{fd, POLLIN, 0};
    const int pr = ppoll(&pf, 1, top, nullptr);
    if (pr < 0 && errno != EINTR) {
      std::fprintf(stderr, "nfq_delay: poll: %s\n", std::strerror(errno));
      break;
    }
    if (pr > 0 && (pf.revents & POLLIN) != 0) {
      for (;;) {  // every message waiting now
        const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n > 0) {
          (void)nfq_handle_packet(h, buf, static_cast<int>(n));
          continue;
        }
        if (n < 0 && errno == ENOBUFS) {  // the socket overflowed: the kernel dropped some
          ++overruns;
          continue;
        }
        break;
      }
    }
  }
  // Whatever is still held goes now: nothing stays queued after the program.
  for (const Held& p : st.held) (void)nfq_set_verdict(qh, p.id, NF_ACCEPT, 0, nullptr);
  nfq_destroy_queue(qh);
  nfq_close(h);
  const digitus::bench::Summary applied = digitus::bench::summarize(std::move(applied_us));
  std::printf(
      "nfq_delay: queue %ld: %llu packets delayed by %.3f ms: applied p50 %.0f us, p99 %.0f us, "
      "max %.0f us; held at most %zu; socket overruns %llu, verdict errors %llu\n",
      queue, static_cast<unsigned long long>(st.packets), delay_ms, applied.median, applied.p99,
      applied.max, st.max_held,
      static_cast<unsigned long long>(overruns), static_cast<unsigned long long>(verdict_errors));
  return 0;
}
