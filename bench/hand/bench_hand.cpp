// The ability-hand backend's cost per tick and the serial round trip, against the emulator
// over a real pseudo-terminal: 100 Hz with reply variant 2 at 460800 baud, 1 kHz with variant
// 3 at 1 Mbaud. A pty does not pace bytes at the baud rate, so the line time a real link adds
// is printed beside it (10 bits a byte). Prints p50 / p99; asserts nothing.
//   digitus-bench-hand [seconds per case, default 5]
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <thread>
#include <vector>

#include "digitus/gateway/ability_hand_backend.hpp"
#include "digitus/hand_emulator/hand_emulator.hpp"

using namespace digitus;

namespace {
// Stuffed size without escapes: the two flags around the frame.
std::size_t ah_reply(int variant) { return gateway::ahand::reply_bytes(variant) + 2; }
double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}
void sleep_until(std::uint64_t t) {
  timespec ts{static_cast<time_t>(t / 1'000'000'000ULL), static_cast<long>(t % 1'000'000'000ULL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}
void run_case(const char* name, double rate_hz, int variant, int baud, double seconds) {
  gateway::PtyPair pty;
  hand_emulator::HandEmulator emu(hand_emulator::EmulatorOptions{});
  std::atomic<bool> stop{false};
  std::thread t([&] { (void)emu.run(pty.master(), stop); });
  gateway::AbilityHandOptions o;
  o.device = pty.slave_path();
  o.baud = baud;
  o.reply_variant = variant;
  const double ts = 1.0 / rate_hz;
  gateway::AbilityHandBackend b(o, ts);
  const auto n = static_cast<std::size_t>(seconds * rate_hz);
  std::vector<double> rtt, busy, tick;
  rtt.reserve(n);
  busy.reserve(n);
  tick.reserve(n);
  bus::Actuation a;
  bus::EncoderSample e;
  std::array<bus::FingerState, 6> st{};
  const auto period = static_cast<std::uint64_t>(ts * 1e9);
  std::uint64_t next = gateway::monotonic_ns() + period;
  std::size_t ok = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sleep_until(next);
    next += period;
    a.duty_pct[1] = 20.0 * ((k / 50) % 2 == 0 ? 1 : -1);
    const std::uint64_t t0 = gateway::monotonic_ns();
    (void)b.send(a);
    const gateway::ExchangeTiming x = b.exchange_once();
    if (b.take_encoder(e)) b.refine_states(st);
    const std::uint64_t t1 = gateway::monotonic_ns();
    if (!x.ok) continue;
    ++ok;
    rtt.push_back(static_cast<double>(x.round_trip_ns) * 1e-3);
    busy.push_back(static_cast<double>(x.busy_ns) * 1e-3);
    tick.push_back(static_cast<double>(t1 - t0) * 1e-3);
  }
  stop.store(true);
  t.join();
  const std::size_t cmd = 15 + 2, reply = ah_reply(variant);
  const double line_us = static_cast<double>(cmd + reply) * 10.0 / baud * 1e6;
  std::printf(
      "%-28s ticks %zu ok %zu | backend own time p50 %7.1f us p99 %7.1f us | whole tick "
      "p50 %7.1f us p99 %7.1f us | pty round trip p50 %7.1f us p99 %7.1f us | + line time at "
      "%d baud %.0f us (%zu + %zu bytes stuffed, min)\n",
      name, n, ok, pct(busy, 0.5), pct(busy, 0.99), pct(tick, 0.5), pct(tick, 0.99), pct(rtt, 0.5),
      pct(rtt, 0.99), baud, line_us, cmd, reply);
}
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
  if (!(seconds > 0)) {
    std::fprintf(stderr, "digitus-bench-hand: error: seconds must be > 0\n");
    return 2;
  }
  run_case("100 Hz, variant 2, 460800", 100.0, 2, 460800, seconds);
  run_case("1 kHz, variant 3, 1000000", 1000.0, 3, 1000000, seconds);
  return 0;
}
