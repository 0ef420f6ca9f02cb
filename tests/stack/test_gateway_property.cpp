// Property test of the gateway: a seeded generator of 1e6 random event streams (owners,
// sequences, ticks, duplicates, NaN, out-of-range duties, e-stops, liveliness losses, plant
// restarts, deadlines), each checked after every event against the invariants of
// docs/gateway.md. The expectations are kept by the test itself from the events it sent and
// the verdicts it got, never read back from the core's own bookkeeping.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <cstdio>
#include <cstdlib>

#include "digitus/gateway/gateway_core.hpp"

using namespace digitus;
using gateway::FingerMode;
using gateway::Verdict;

namespace {
constexpr std::size_t kF = 6;
constexpr std::uint64_t kTsNs = 10'000'000;

struct Shadow {  // what the test knows of one finger, from its own events
  std::uint64_t sent = 0;
  std::array<std::uint64_t, gateway::kVerdictCount> verdicts{};
  std::uint64_t safe_entries = 0;
  // Admitted commands since the finger was last not-SAFE-eligible: (tick, estop at the time).
  std::vector<std::uint64_t> streak_ticks;
  bool streak_broken = false;
  FingerMode mode = FingerMode::kOff;
};

std::string describe(const bus::MotorCommand& c) {
  std::ostringstream s;
  s << "finger " << int(c.finger) << " tick " << c.tick << " seq " << c.seq << " id "
    << c.controller_id << " duty " << c.duty_pct;
  return s.str();
}
}  // namespace

// A failed invariant stops the test naming the stream, the event and the condition; passing
// checks cost one branch (Catch's own assertions would cost more than the gateway itself).
#define PROP(cond)                                                                       \
  do {                                                                                   \
    if (!(cond))                                                                         \
      FAIL("stream " << stream << " event " << e << ": " #cond                         \
                     << (is_command ? " after command " + describe(c) : std::string()) \
                     << " (verdict " << gateway::to_string(v) << ")");                   \
  } while (0)

TEST_CASE("gateway property - 1e6 random streams keep every safety invariant", "[property]") {
  std::mt19937_64 rng(0xD161705);
  std::uniform_int_distribution<int> pct(0, 99);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::uint64_t events = 0, transitions_checked = 0, accepted_total = 0;
  const int kStreams = 1'000'000;
  // PROP_TRACE=N prints stream N's events (to read a failure's history).
  const int trace = std::getenv("PROP_TRACE") ? std::atoi(std::getenv("PROP_TRACE")) : -1;
  for (int stream = 0; stream < kStreams; ++stream) {
    gateway::GatewayConfig cfg;
    cfg.mode = pct(rng) < 30 ? gateway::ClockMode::kLockstep : gateway::ClockMode::kWall;
    cfg.recover_count = 1 + pct(rng) % 4;
    cfg.duty_limit_pct = pct(rng) < 50 ? 100.0 : 60.0;
    cfg.rate_limit_pct_per_tick = pct(rng) < 50 ? 100.0 : 25.0;
    cfg.startup_grace_s = 0.05;
    cfg.lockstep_deadline_s = 0.02;  // the streams span well under a second of time
    for (std::size_t f = 0; f < kF; ++f) cfg.active[f] = pct(rng) < 85;
    gateway::GatewayCore core(cfg);
    std::array<Shadow, kF> sh{};
    std::array<bus::FingerState, kF> states{};
    std::array<std::uint64_t, 4> seq{};  // per controller id 1..3
    std::uint64_t now = 1'000'000'000, tick = 0, unknown_sent = 0;
    std::uint32_t epoch = 1;
    bool estop = false, has_tick = false;
    std::array<double, kF> last_act{};
    const int length = 4 + pct(rng) % 28;
    int e = 0;
    bool is_command = false;
    bus::MotorCommand c;
    Verdict v = Verdict::kAccepted;
    for (e = 0; e < length; ++e, ++events) {
      const int kind = pct(rng);
      now += static_cast<std::uint64_t>(pct(rng) % 4) * kTsNs / 2;
      is_command = false;
      v = Verdict::kAccepted;
      if (kind < 25) {  // a plant tick: next, a skip, a repeat, an old one, a restart
        const int t = pct(rng);
        bus::EncoderSample s;
        s.epoch = epoch;
        if (t < 6) {
          s.epoch = ++epoch;
          s.tick = 0;
          for (auto& f : sh) f.streak_broken = true;  // a new session starts every count
        } else if (t < 12 && has_tick && tick > 0) {
          s.tick = tick - 1;  // out of order: ignored
        } else if (t < 20 && has_tick) {
          s.tick = tick;
        } else {
          s.tick = has_tick ? tick + 1 + static_cast<std::uint64_t>(pct(rng) % 3) : 0;
        }
        for (auto& n : s.counts) n = pct(rng) - 10;  // within and beyond the joint limits
        const bool took = core.on_encoder(s, now, states);
        if (took) {
          has_tick = true;
          tick = s.tick;
        }
      } else if (kind < 80) {  // a command
        is_command = true;
        const int r = pct(rng);
        c.finger = static_cast<std::uint8_t>(r < 3 ? 6 + pct(rng) % 250 : pct(rng) % kF);
        c.controller_id = static_cast<std::uint32_t>(1 + pct(rng) % 3);
        const int sq = pct(rng);
        auto& s = seq[c.controller_id];
        c.seq = sq < 80 ? ++s : (sq < 90 ? s : (s > 2 ? s - 2 : 1));  // new, repeat, back
        if (sq >= 95) s = 0;  // a restarted process counts from 1 again
        const int tk = pct(rng);
        c.tick = tk < 70 ? tick : (tk < 80 ? tick + 1 : (tick >= 2 ? tick - pct(rng) % 3 : 0));
        const int d = pct(rng);
        c.duty_pct = d < 80   ? static_cast<double>(pct(rng)) * 2.0 - 99.0
                     : d < 85 ? nan
                     : d < 88 ? -inf
                     : d < 94 ? 150.0
                              : -100.0;
        v = core.on_command(c, now, 100 + c.controller_id);
        if (c.finger >= kF) {
          ++unknown_sent;
          PROP(v == Verdict::kUnknownFinger);
        } else {
          Shadow& f = sh[c.finger];
          ++f.sent;
          ++f.verdicts[static_cast<std::size_t>(v)];
          // Content rules, restated from the command and the test's own plant tick.
          const bool finite = std::isfinite(c.duty_pct);
          if (!cfg.active[c.finger]) PROP(v == Verdict::kUnknownFinger);
          else if (!has_tick) PROP(v == Verdict::kNoState);
          else if (!finite) PROP(v == Verdict::kNotFinite);
          else if (std::fabs(c.duty_pct) > 100.0) PROP(v == Verdict::kOutOfRange);
          else if (c.tick > tick) PROP(v == Verdict::kFuture);
          if (gateway::accepted(v)) {
            PROP(finite);
            PROP(std::fabs(c.duty_pct) <= 100.0);
            ++accepted_total;
            f.streak_ticks.push_back(c.tick);
            if (estop) f.streak_broken = true;  // commands under e-stop never count
          } else if (cfg.active[c.finger]) {
            f.streak_broken = true;
          }
        }
      } else if (kind < 86) {
        estop = !estop;
        core.on_estop(estop);
        for (auto& f : sh) f.streak_broken = true;
      } else if (kind < 90) {
        (void)core.on_liveliness_lost(100 + static_cast<std::uint64_t>(1 + pct(rng) % 3));
      } else {
        (void)core.check_deadlines(now);
      }
      // ---- invariants after every event ----
      bus::Actuation a;
      core.actuation(a);
      if (stream == trace)
        std::fprintf(stderr, "event %d kind %d tick %llu epoch %u estop %d command %s: %s; modes",
                     e, kind, static_cast<unsigned long long>(tick), epoch, estop ? 1 : 0,
                     is_command ? describe(c).c_str() : "-", gateway::to_string(v));
      if (stream == trace)
        for (std::size_t f = 0; f < kF; ++f)
          std::fprintf(stderr, " %d/%g%s", static_cast<int>(core.mode(f)), a.duty_pct[f],
                       f + 1 < kF ? "" : "\n");
      PROP(a.epoch == core.epoch());
      for (std::size_t f = 0; f < kF; ++f) {
        const FingerMode m = core.mode(f);
        // Nothing unvalidated reaches the actuation: finite, within the clamp, 0 unless ACTIVE.
        PROP(std::isfinite(a.duty_pct[f]));
        PROP(std::fabs(a.duty_pct[f]) <= cfg.duty_limit_pct);
        if (m != FingerMode::kActive || !cfg.active[f]) PROP(a.duty_pct[f] == 0.0);
        // A changed duty comes only with an accepted command for that finger, and moves by at
        // most the rate limit from what was applied before.
        if (a.duty_pct[f] != last_act[f]) {
          const bool mine = is_command && c.finger == f && v == Verdict::kAccepted;
          const bool to_zero = a.duty_pct[f] == 0.0 && m != FingerMode::kActive;
          PROP((mine || to_zero));
          // (or to 0: the joint guard stops a duty that pushes into a joint limit)
          if (mine && sh[f].mode == FingerMode::kActive)
            PROP(std::fabs(a.duty_pct[f] - last_act[f]) <= cfg.rate_limit_pct_per_tick + 1e-9 ||
                 a.duty_pct[f] == 0.0);
        }
        last_act[f] = a.duty_pct[f];
        // E-stop latches: no finger is ACTIVE while it is engaged.
        if (estop) PROP(m != FingerMode::kActive);
        // SAFE -> ACTIVE only after recover_count admitted commands for consecutive fresh
        // ticks, none rejected in between, all after the e-stop's release.
        Shadow& s = sh[f];
        if (s.mode == FingerMode::kSafe && m == FingerMode::kActive) {
          ++transitions_checked;
          PROP(is_command);
          PROP(c.finger == f);
          const auto n = static_cast<std::size_t>(cfg.recover_count);
          PROP(s.streak_ticks.size() >= n);
          for (std::size_t i = s.streak_ticks.size() - n + 1; i < s.streak_ticks.size(); ++i)
            PROP(s.streak_ticks[i] == s.streak_ticks[i - 1] + 1);
        }
        if (m == FingerMode::kSafe && s.mode != FingerMode::kSafe) ++s.safe_entries;
        if (m != FingerMode::kSafe || s.streak_broken) {
          s.streak_ticks.clear();
          s.streak_broken = false;
        }
        s.mode = m;
      }
    }
    // The counters add up to what was sent and seen.
    bus::GatewayStatus st;
    core.status(st);
    std::uint64_t invalid = core.unknown_finger_commands(), stale = 0;
    for (std::size_t f = 0; f < kF; ++f)
      if (!cfg.active[f]) unknown_sent += sh[f].sent;
    PROP(core.unknown_finger_commands() == unknown_sent);
    for (std::size_t f = 0; f < kF; ++f) {
      const auto& n = core.counters(f);
      const Shadow& s = sh[f];
      std::uint64_t sum = 0;
      for (std::size_t i = 0; i < gateway::kVerdictCount; ++i) {
        if (static_cast<Verdict>(i) == Verdict::kUnknownFinger) continue;
        PROP(n.verdicts[i] == s.verdicts[i]);
        sum += n.verdicts[i];
      }
      if (cfg.active[f]) PROP(sum == s.sent);
      PROP(n.accepted == s.verdicts[0] + s.verdicts[1]);
      PROP(n.stale == s.verdicts[static_cast<std::size_t>(Verdict::kStale)]);
      PROP(n.safe_transitions == s.safe_entries);
      invalid += n.invalid;
      stale += n.stale;
    }
    PROP(st.invalid_commands == invalid);
    PROP(st.stale_commands == stale);
  }
  CHECK(events > 10'000'000);
  CHECK(transitions_checked > 1000);  // the recovery rule was exercised, not only stated
  CHECK(accepted_total > 1'000'000);
  WARN("property: " << kStreams << " streams, " << events << " events, " << accepted_total
                    << " accepted commands, " << transitions_checked
                    << " SAFE -> ACTIVE recoveries checked");
}
