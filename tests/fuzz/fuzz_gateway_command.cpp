// Fuzz target: the gateway's command path (digitus::gateway::GatewayCore, docs/gateway.md).
// The input is decoded into a configuration and a sequence of events: encoder samples (plant
// ticks, restarts), MotorCommands (owners, sequences, ticks, duties including NaN, inf and
// out-of-range values), e-stops, liveliness losses, deadline checks and the passing of time.
// After every event the safety invariants must hold, else the target aborts:
//   - every actuation duty is finite and |duty| <= duty_limit_pct;
//   - a finger's duty is 0 unless the finger is ACTIVE (and active in the config);
//   - no finger is ACTIVE while the e-stop is engaged;
//   - a rejected command changes no actuation duty; an accepted one changes only its own
//     finger's, by at most rate_limit_pct_per_tick from what was applied before (or to 0: the
//     joint guard).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "digitus/common/error.hpp"
#include "digitus/gateway/gateway_core.hpp"
#include "fuzz_support.hpp"

namespace {
using namespace digitus;
using gateway::FingerMode;
using gateway::kFingers;

/// Reads the input byte by byte; 0 once it is used up.
struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  bool empty() const { return n == 0; }
  std::uint8_t u8() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | u8();
    return v;
  }
  double f64() {
    const std::uint64_t bits = u64();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
};

double duty_from(Bytes& in) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kTable[] = {0.0,    1.0,   -1.0,   12.5, -37.0,  50.0,   99.9,
                                      100.0,  -100.0, 100.000001, -100.5, 150.0, 1e300, -1e300,
                                      kNan,   kInf,  -kInf,  5e-324, -0.0};
  constexpr std::size_t kN = sizeof(kTable) / sizeof(kTable[0]);
  const std::uint8_t b = in.u8();
  if (b < 2 * kN) return kTable[b % kN];
  if (b < 200) return (static_cast<double>(b) - 150.0) * 2.5;  // -100 .. 122.5
  return in.f64();                                               // any bit pattern
}

gateway::GatewayConfig config_from(Bytes& in) {
  gateway::GatewayConfig c;
  const std::uint8_t flags = in.u8();
  c.mode = (flags & 1) ? gateway::ClockMode::kLockstep : gateway::ClockMode::kWall;
  c.joint_guard = (flags & 2) != 0;
  const std::uint8_t active = in.u8();
  for (std::size_t f = 0; f < kFingers; ++f) c.active[f] = active == 0 || ((active >> f) & 1);
  static constexpr double kTs[] = {0.01, 0.001, 0.02, 0.005};
  c.ts_s = kTs[(flags >> 2) & 3];
  c.duty_limit_pct = 1.0 + in.u8() % 100;          // 1 .. 100
  c.rate_limit_pct_per_tick = 0.5 + in.u8() % 101;  // 0.5 .. 100.5
  c.deadline_ts = 1.0 + (in.u8() % 8) * 0.5;        // 1 .. 4.5
  c.startup_grace_s = (in.u8() % 4) * 0.01;         // 0 .. 0.03 s (ticks of 10 ms)
  c.recover_count = 1 + in.u8() % 8;
  if (flags & 16) {
    for (std::size_t f = 0; f < kFingers; ++f) c.deg_per_count[f] = 0.1 + (in.u8() % 20) * 0.2;
  }
  return c;
}

struct Checker {
  const gateway::GatewayCore& core;
  double limit() const { return core.config().duty_limit_pct; }

  bus::Actuation snapshot() const {
    bus::Actuation a;
    core.actuation(a);
    return a;
  }
  void invariants(const bus::Actuation& a) const {
    const auto& cfg = core.config();
    for (std::size_t f = 0; f < kFingers; ++f) {
      const double d = a.duty_pct[f];
      DIGITUS_FUZZ_CHECK(std::isfinite(d));
      DIGITUS_FUZZ_CHECK(std::fabs(d) <= limit());
      DIGITUS_FUZZ_CHECK(d == core.applied_duty(f));
      const FingerMode m = core.mode(f);
      if (m != FingerMode::kActive || !cfg.active[f]) DIGITUS_FUZZ_CHECK(d == 0.0);
      if (!cfg.active[f]) DIGITUS_FUZZ_CHECK(m == FingerMode::kOff);
      if (core.estop()) {
        DIGITUS_FUZZ_CHECK(m != FingerMode::kActive);
        DIGITUS_FUZZ_CHECK(d == 0.0);
      }
    }
  }
  void after_command(const bus::Actuation& before, gateway::Verdict v, std::size_t finger) const {
    const bus::Actuation a = snapshot();
    invariants(a);
    for (std::size_t f = 0; f < kFingers; ++f) {
      if (!gateway::accepted(v) || f != finger) {
        DIGITUS_FUZZ_CHECK(a.duty_pct[f] == before.duty_pct[f]);  // nothing unvalidated
      } else {
        // The joint guard may zero a duty at once; anything else moves by the rate limit.
        const double step = std::fabs(a.duty_pct[f] - before.duty_pct[f]);
        DIGITUS_FUZZ_CHECK(a.duty_pct[f] == 0.0 ||
                           step <= core.config().rate_limit_pct_per_tick * (1 + 1e-12) + 1e-12);
      }
    }
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in{data, size};
  const gateway::GatewayConfig cfg = config_from(in);
  gateway::GatewayCore core(cfg);  // the decoded config is always valid: a throw is a finding
  const Checker check{core};
  const auto ts_ns = static_cast<std::uint64_t>(std::llround(cfg.ts_s * 1e9));

  std::uint64_t now = 1'000'000'000;
  std::uint64_t tick = 0;
  std::uint32_t epoch = 1;
  std::array<std::uint64_t, 8> seq{};
  std::array<bus::FingerState, kFingers> states{};
  check.invariants(check.snapshot());

  for (int events = 0; !in.empty() && events < 4096; ++events) {
    const std::uint8_t op = in.u8();
    switch (op % 8) {
      case 0:
      case 1: {  // plant tick: usually the next one, sometimes repeated, skipped, old or a restart
        const std::uint8_t how = in.u8();
        if (how < 160) {
          ++tick;
        } else if (how < 200) {
          tick += 1 + how % 5;
        } else if (how < 230) {
          tick = tick >= (how % 4) ? tick - (how % 4) : 0;  // repeated or older
        } else if (how < 250) {
          epoch = epoch * 2654435761U + how;  // restarted plant: ticks from 0 again
          if (epoch == 0) epoch = 1;
          tick = how % 3;
        } else {
          tick = in.u64();
        }
        bus::EncoderSample s;
        s.tick = tick;
        s.seq = tick;
        s.epoch = epoch;
        s.stamp_ns = now;
        for (std::size_t f = 0; f < kFingers; ++f) {
          const std::uint8_t b = in.u8();
          s.counts[f] = b < 250 ? static_cast<std::int32_t>(b) - 20
                                : static_cast<std::int32_t>(in.u64() & 0xffffffffU);
          s.current_a[f] = 0.1 * b;
        }
        now += ts_ns / 4;
        (void)core.on_encoder(s, now, states);
        for (const bus::FingerState& st : states) {
          DIGITUS_FUZZ_CHECK(std::isfinite(st.position_deg));
          DIGITUS_FUZZ_CHECK(std::isfinite(st.velocity_deg_s));
          DIGITUS_FUZZ_CHECK(!(st.applied_duty_pct > cfg.duty_limit_pct));
        }
        check.invariants(check.snapshot());
        break;
      }
      case 2:
      case 3:
      case 4: {  // a MotorCommand
        const std::uint8_t who = in.u8();
        bus::MotorCommand c;
        c.finger = static_cast<std::uint8_t>(who % 8);  // 6, 7: unknown fingers
        c.controller_id = 1 + (who >> 3) % 3;
        const std::uint64_t writer = (who >> 5) % 4;    // 0: writer unknown
        const std::uint8_t t = in.u8();
        const int dt = static_cast<int>(t % 7) - 4;     // tick - 4 .. tick + 2
        c.tick = (t >= 250) ? in.u64() : (dt < 0 && tick < std::uint64_t(-dt)) ? 0 : tick + dt;
        const std::uint8_t sq = in.u8();
        std::uint64_t& last = seq[c.finger];
        if (sq < 200) {
          last += 1;
        } else if (sq < 230) {
          // a duplicate (same seq)
        } else if (sq < 250) {
          last = last > 3 ? last - 3 : 0;  // a restarted controller counting again
        } else {
          last = in.u64();
        }
        c.seq = last;
        c.duty_pct = duty_from(in);
        c.stamp_ns = now;
        const bus::Actuation before = check.snapshot();
        const gateway::Verdict v = core.on_command(c, now, writer);
        if (c.finger >= kFingers || !cfg.active[c.finger])
          DIGITUS_FUZZ_CHECK(v == gateway::Verdict::kUnknownFinger);
        if (!std::isfinite(c.duty_pct) || std::fabs(c.duty_pct) > 100.0)
          DIGITUS_FUZZ_CHECK(!gateway::accepted(v));
        check.after_command(before, v, c.finger);
        break;
      }
      case 5: {  // e-stop engaged / released
        core.on_estop((in.u8() & 1) != 0);
        check.invariants(check.snapshot());
        if (core.estop())
          for (std::size_t f = 0; f < kFingers; ++f)
            if (cfg.active[f]) DIGITUS_FUZZ_CHECK(core.mode(f) == FingerMode::kSafe ||
                                                   core.mode(f) == FingerMode::kOff);
        break;
      }
      case 6: {  // a writer lost liveliness
        (void)core.on_liveliness_lost(in.u8() % 4);
        check.invariants(check.snapshot());
        break;
      }
      default: {  // time passes; deadline supervision and the lockstep question
        const std::uint8_t b = in.u8();
        now += (b < 128) ? ts_ns * b / 16 : static_cast<std::uint64_t>(b) * ts_ns;
        (void)core.watching(now);
        (void)core.check_deadlines(now);
        (void)core.ready(now);
        check.invariants(check.snapshot());
        break;
      }
    }
  }
  bus::GatewayStatus st;
  core.status(st);
  return 0;
}
