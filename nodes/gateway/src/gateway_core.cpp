#include "digitus/gateway/gateway_core.hpp"

#include <algorithm>
#include <cmath>

#include "digitus/common/error.hpp"
#include "digitus/controller/duty_rules.hpp"

namespace digitus::gateway {

ClockMode parse_clock_mode(const std::string& s) {
  if (s == "wall") return ClockMode::kWall;
  if (s == "lockstep") return ClockMode::kLockstep;
  throw ConfigError("clock mode '" + s + "' is unknown; allowed: wall, lockstep");
}
const char* to_string(ClockMode m) { return m == ClockMode::kWall ? "wall" : "lockstep"; }

const char* to_string(FingerMode m) {
  switch (m) {
    case FingerMode::kOff:
      return "off";
    case FingerMode::kActive:
      return "active";
    case FingerMode::kSafe:
      return "safe";
  }
  return "?";
}

const char* to_string(SafeCause c) {
  switch (c) {
    case SafeCause::kNone:
      return "none";
    case SafeCause::kDeadline:
      return "deadline";
    case SafeCause::kLiveliness:
      return "liveliness";
    case SafeCause::kEmergencyStop:
      return "estop";
    case SafeCause::kPlantLost:
      return "plant_lost";
  }
  return "?";
}

const char* to_string(Verdict v) {
  const auto i = static_cast<std::size_t>(v);
  return i < bus::kGatewayVerdictNames.size() ? bus::kGatewayVerdictNames[i] : "?";
}

GatewayConfig::GatewayConfig() {
  deg_per_count.fill(360.0 / 250.0);  // paper fig. 3: 250 counts per output turn
  min_deg.fill(0.0);
  // plant_sim/config/hand_default.yaml end stops (thumb, index, middle, ring, little, abduction)
  max_deg = {90.0, 110.0, 110.0, 110.0, 100.0, 90.0};
}

void GatewayConfig::validate() const {
  auto need = [](bool ok, const std::string& field, const std::string& allowed) {
    if (!ok) throw ConfigError("gateway config: '" + field + "' out of range; allowed: " + allowed);
  };
  need(std::isfinite(ts_s) && ts_s >= 1e-4 && ts_s <= 1.0, "ts", "0.0001..1 s");
  need(std::isfinite(duty_limit_pct) && duty_limit_pct > 0 && duty_limit_pct <= 100,
       "duty_limit_pct", "(0, 100]");
  need(std::isfinite(rate_limit_pct_per_tick) && rate_limit_pct_per_tick > 0 &&
           rate_limit_pct_per_tick <= 200,
       "rate_limit_pct_per_tick", "(0, 200]");
  need(std::isfinite(deadline_ts) && deadline_ts >= 1 && deadline_ts <= 100, "deadline_ts",
       "1..100 sample periods");
  need(std::isfinite(startup_grace_s) && startup_grace_s >= 0 && startup_grace_s <= 600,
       "startup_grace_s", "0..600 s");
  need(std::isfinite(lockstep_deadline_s) && lockstep_deadline_s >= 0.001 &&
           lockstep_deadline_s <= 600,
       "lockstep_deadline_s", "0.001..600 s");
  need(recover_count >= 1 && recover_count <= 10000, "recover_count", "1..10000");
  need(std::isfinite(cpu_stall_credit_s) && cpu_stall_credit_s >= 0 && cpu_stall_credit_s <= 0.1,
       "cpu_stall_credit_s", "0..0.1 s (0: no CPU watch)");
  for (std::size_t f = 0; f < kFingers; ++f) {
    const std::string name(bus::finger_name(static_cast<std::uint8_t>(f)));
    need(std::isfinite(deg_per_count[f]) && deg_per_count[f] > 0.0 && deg_per_count[f] <= 360.0,
         "calibration." + name + ".deg_per_count",
         "(0, 360] deg per count (positive duty must raise the angle: the joint guard relies on "
         "it; correct a reversed encoder in the hand backend)");
    need(std::isfinite(min_deg[f]) && std::isfinite(max_deg[f]) && min_deg[f] < max_deg[f],
         "calibration." + name + ".min_deg/max_deg", "finite, min < max");
  }
}

GatewayCore::GatewayCore(const GatewayConfig& config)
    : config_(config), validator_(config.mode, config.active) {
  config_.validate();
  for (auto& f : fingers_) f.fsm = FingerFsm(config_.recover_count);
}

void GatewayCore::new_epoch(std::uint32_t epoch) noexcept {
  if (has_tick_) ++epoch_changes_;
  epoch_ = epoch;
  has_tick_ = false;
  for (FingerSlot& s : fingers_) {
    s.own.new_epoch();
    s.fsm.new_epoch();
    s.pending = false;
    s.has_position = false;
  }
  samples_.fill(Sample{});
}

bool GatewayCore::on_encoder(const bus::EncoderSample& s, std::uint64_t now_ns,
                             std::array<bus::FingerState, kFingers>& out) noexcept {
  if (!started_) {
    started_ = true;
    start_ns_ = now_ns;
  }
  if (!has_tick_ || s.epoch != epoch_) {
    new_epoch(s.epoch);  // the first sample, or a restarted plant
  } else if (s.tick < tick_) {
    return false;
  }
  has_tick_ = true;
  tick_ = s.tick;
  tick_start_ns_ = now_ns;
  samples_[s.tick % samples_.size()] = Sample{s.tick, now_ns, 0, true};
  for (std::size_t f = 0; f < kFingers; ++f) {
    FingerSlot& slot = fingers_[f];
    const double pos = static_cast<double>(s.counts[f]) * config_.deg_per_count[f];
    bus::FingerState& st = out[f];
    st.finger = static_cast<std::uint8_t>(f);
    st.stamp_ns = now_ns;
    st.seq = s.tick;
    st.tick = s.tick;
    st.epoch = s.epoch;
    // Over the ticks since the last sample (a skipped sample must not double it); a
    // repeated tick repeats its velocity; the first sample of a session has none.
    if (!slot.has_position) {
      slot.velocity_deg_s = 0.0;
    } else if (s.tick > slot.position_tick) {
      slot.velocity_deg_s = (pos - slot.position_deg) /
                            (static_cast<double>(s.tick - slot.position_tick) * config_.ts_s);
    }
    st.position_deg = pos;
    st.velocity_deg_s = slot.velocity_deg_s;
    st.current_a = s.current_a[f];
    st.applied_duty_pct = applied_duty(f);  // what the plant held up to this tick
    slot.position_deg = pos;
    slot.position_tick = s.tick;
    slot.has_position = true;
    if (!slot.pending && !(slot.own.has_tick() && slot.own.last_tick() == tick_)) {
      slot.pending = true;
      slot.pending_tick = tick_;
      slot.pending_since_ns = now_ns;
      slot.stall_credit_ns = 0;
    }
  }
  (void)check_deadlines(now_ns);
  return true;
}

Verdict GatewayCore::reject(FingerSlot& s, Verdict v) noexcept {
  ++s.n.verdicts[static_cast<std::size_t>(v)];
  switch (v) {
    case Verdict::kStale:
      ++s.n.stale;
      break;
    case Verdict::kOutOfSequence:
      ++s.n.out_of_sequence;
      ++s.n.invalid;
      break;
    case Verdict::kWrongOwner:
      ++s.n.wrong_owner;
      ++s.n.invalid;
      break;
    default:
      ++s.n.invalid;
      break;
  }
  s.fsm.on_rejected();  // recovery needs valid commands for consecutive ticks
  return v;
}

Verdict GatewayCore::on_command(const bus::MotorCommand& c, std::uint64_t now_ns,
                                std::uint64_t writer) noexcept {
  if (!started_) {
    started_ = true;
    start_ns_ = now_ns;
  }
  const Verdict content = validator_.check(c, has_tick_, tick_);
  if (content == Verdict::kUnknownFinger) {
    ++invalid_unknown_finger_;
    return content;
  }
  FingerSlot& s = fingers_[c.finger];
  // Too late to apply, but the owner is alive and answered that tick: its deadline is met.
  if (content == Verdict::kStale && s.own.has_owner() && s.own.owner_writer() == writer)
    answered(s, c.tick);
  if (content != Verdict::kAccepted) return reject(s, content);
  const FingerMode before = s.fsm.mode();
  const Verdict owned = s.own.admit(c, writer, s.fsm.live());
  if (owned != Verdict::kAccepted) return reject(s, owned);
  s.n.takeovers = s.own.takeovers();
  s.last_valid_ns = now_ns;
  answered(s, c.tick);
  s.ever_commanded = true;
  ++s.n.accepted;
  const Verdict v = s.fsm.on_admitted(c.tick);
  ++s.n.verdicts[static_cast<std::size_t>(v)];
  s.n.safe_transitions = s.fsm.safe_transitions();
  s.n.recoveries = s.fsm.recoveries();
  if (v != Verdict::kAccepted) return v;
  if (before != FingerMode::kActive) s.duty = 0.0;  // resume from 0, rate-limited
  s.duty = shape_duty(c.finger, c.duty_pct);
  return v;
}

double GatewayCore::shape_duty(std::size_t f, double duty) noexcept {
  FingerSlot& s = fingers_[f];
  const controller::DutyLimits limits{config_.duty_limit_pct, config_.rate_limit_pct_per_tick,
                                      config_.joint_guard, config_.min_deg[f], config_.max_deg[f]};
  const controller::DutyShaped r = controller::shape_duty(limits, duty, s.duty, s.position_deg);
  s.n.clamped += r.clamped ? 1 : 0;
  s.n.rate_limited += r.rate_limited ? 1 : 0;
  s.n.joint_guarded += r.joint_guarded ? 1 : 0;
  return r.duty;
}

void GatewayCore::answered(FingerSlot& s, std::uint64_t tick) noexcept {
  if (!s.pending || tick < s.pending_tick) return;
  if (tick >= tick_) {
    s.pending = false;
    return;
  }
  // The oldest tick still unanswered is the first one after `tick` that had a sample (the
  // plant may skip ticks); its sample's time starts its deadline. Older than the ring: the
  // current tick's.
  s.pending_tick = tick_;
  s.pending_since_ns = tick_start_ns_;
  s.stall_credit_ns = 0;
  bool found = false;
  for (const Sample& m : samples_)
    if (m.set && m.tick > tick && m.tick <= tick_ && (!found || m.tick < s.pending_tick)) {
      found = true;
      s.pending_tick = m.tick;
      s.pending_since_ns = m.ns;  // with the CPU stall credit its deadline already has
      s.stall_credit_ns = m.stall_credit_ns;
    }
}

void GatewayCore::go_safe(FingerSlot& s, SafeCause cause, bool from_off) noexcept {
  if (s.fsm.on_fault(cause, from_off)) s.duty = 0.0;  // type-1 plant: zero duty holds
  s.n.safe_transitions = s.fsm.safe_transitions();
}

int GatewayCore::on_liveliness_lost(std::uint64_t writer) noexcept {
  if (writer == 0) return 0;
  // A lease is wall time, which a lockstep run does not keep: there a loaded machine that
  // stops a controller past its lease (10 Ts) must not change the run, and the lockstep
  // deadline (lockstep_deadline_s) alone takes a silent controller as dead.
  const bool acts = config_.mode == ClockMode::kWall;
  int owned = 0;
  for (std::size_t f = 0; f < kFingers; ++f) {
    FingerSlot& s = fingers_[f];
    if (!config_.active[f] || !s.own.has_owner() || s.own.owner_writer() != writer) continue;
    ++owned;
    ++s.n.liveliness_losses;
    if (acts) go_safe(s, SafeCause::kLiveliness);
  }
  return owned;
}

int GatewayCore::on_plant_lost() noexcept {
  int n = 0;
  for (std::size_t f = 0; f < kFingers; ++f) {
    FingerSlot& s = fingers_[f];
    if (!config_.active[f] || s.fsm.mode() != FingerMode::kActive) continue;
    go_safe(s, SafeCause::kPlantLost);
    s.pending = false;  // no tick is waiting: the plant, not the controller, is missing
    ++n;
  }
  return n;
}

void GatewayCore::on_estop(bool engaged) noexcept {
  estop_ = engaged;
  for (std::size_t f = 0; f < kFingers; ++f) {
    FingerSlot& s = fingers_[f];
    if (!config_.active[f]) continue;
    s.fsm.on_estop(engaged);
    if (s.fsm.mode() == FingerMode::kSafe) s.duty = 0.0;
    s.n.safe_transitions = s.fsm.safe_transitions();
  }
}

std::uint64_t GatewayCore::watching(std::uint64_t now_ns) noexcept {
  const auto period = static_cast<std::uint64_t>(std::llround(config_.ts_s * 0.5e9));  // Ts/2
  const std::uint64_t gap = watched_ns_ != 0 && now_ns > watched_ns_ ? now_ns - watched_ns_ : 0;
  if (now_ns > watched_ns_) watched_ns_ = now_ns;
  if (gap <= period) return 0;
  const std::uint64_t blind = gap - period;
  ++blind_gaps_;
  blind_ns_ += blind;
  if (gap > longest_gap_ns_) longest_gap_ns_ = gap;
  // Every time a deadline or a wait runs from moves later by the blind time.
  for (FingerSlot& s : fingers_)
    if (s.pending) s.pending_since_ns += blind;
  for (Sample& m : samples_)
    if (m.set) m.ns += blind;
  tick_start_ns_ += blind;
  start_ns_ += blind;
  // The CPUs' stalls in this gap are credited now, whole: credit_stall must not add them.
  credited_until_ns_ = std::max(credited_until_ns_, now_ns);
  return gap;
}

std::uint64_t GatewayCore::credit_stall(std::uint64_t from_ns, std::uint64_t to_ns) noexcept {
  if (config_.cpu_stall_credit_s <= 0 || config_.mode != ClockMode::kWall) return 0;
  from_ns = std::max(from_ns, credited_until_ns_);
  if (to_ns <= from_ns) return 0;
  credited_until_ns_ = to_ns;
  ++cpu_stalls_;
  cpu_stall_ns_ += to_ns - from_ns;
  const auto cap = static_cast<std::uint64_t>(std::llround(config_.cpu_stall_credit_s * 1e9));
  // A deadline that began at t gets the part of [from, to] after t, up to what is left of
  // its cap. A time already moved by an earlier credit is at most credited_until_ns_, so a
  // stall in progress credited call after call adds up to its whole length.
  auto credit = [&](std::uint64_t& since, std::uint64_t& given) {
    const std::uint64_t begin = std::max(from_ns, since);
    if (to_ns <= begin || given >= cap) return;
    const std::uint64_t add = std::min(to_ns - begin, cap - given);
    since += add;
    given += add;
  };
  for (FingerSlot& s : fingers_)
    if (s.pending) credit(s.pending_since_ns, s.stall_credit_ns);
  for (Sample& m : samples_)
    if (m.set) credit(m.ns, m.stall_credit_ns);
  return to_ns - from_ns;
}

int GatewayCore::check_deadlines(std::uint64_t now_ns) noexcept {
  if (!started_) return 0;
  const double deadline_s = config_.mode == ClockMode::kLockstep
                                ? config_.lockstep_deadline_s
                                : config_.deadline_ts * config_.ts_s;
  const auto deadline = static_cast<std::uint64_t>(std::llround(deadline_s * 1e9));
  const auto grace = static_cast<std::uint64_t>(std::llround(config_.startup_grace_s * 1e9));
  int n = 0;
  for (std::size_t f = 0; f < kFingers; ++f) {
    FingerSlot& s = fingers_[f];
    if (!config_.active[f]) continue;
    // The deadline runs from the first plant tick the finger has not answered: a controller
    // is never blamed for a state it has not received (a late plant, a waiting lockstep).
    const FingerMode m = s.fsm.mode();
    if (m == FingerMode::kActive && s.pending && now_ns > s.pending_since_ns + deadline) {
      ++s.n.deadline_misses;
      go_safe(s, SafeCause::kDeadline);
      ++n;
    } else if (m == FingerMode::kOff && !s.ever_commanded && now_ns > start_ns_ + grace) {
      ++s.n.deadline_misses;  // no controller showed up within the start-up grace
      go_safe(s, SafeCause::kDeadline, true);
      ++n;
    }
  }
  return n;
}

bool GatewayCore::ready(std::uint64_t now_ns) const noexcept {
  if (!has_tick_) return false;
  const auto deadline =
      static_cast<std::uint64_t>(std::llround(config_.deadline_ts * config_.ts_s * 1e9));
  for (std::size_t f = 0; f < kFingers; ++f) {
    const FingerSlot& s = fingers_[f];
    if (!config_.active[f]) continue;
    if (s.own.has_tick() && s.own.last_tick() == tick_) continue;
    const FingerMode m = s.fsm.mode();
    if (m == FingerMode::kActive) return false;  // check_deadlines decides
    if (m == FingerMode::kOff) return false;     // start-up grace, then SAFE
    // SAFE: wait up to one deadline per tick for a (recovering) controller.
    if (now_ns < tick_start_ns_ + deadline) return false;
  }
  return true;
}

double GatewayCore::applied_duty(std::size_t f) const noexcept {
  const FingerSlot& s = fingers_[f];
  return config_.active[f] && s.fsm.live() ? s.duty : 0.0;
}

void GatewayCore::actuation(bus::Actuation& out) const noexcept {
  out.tick = tick_;
  out.epoch = epoch_;
  out.flags = config_.mode == ClockMode::kLockstep ? bus::Actuation::kFlagLockstep : 0U;
  for (std::size_t f = 0; f < kFingers; ++f) {
    const FingerSlot& s = fingers_[f];
    out.duty_pct[f] = applied_duty(f);
    if (config_.active[f] && s.fsm.mode() == FingerMode::kSafe)
      out.flags |= bus::Actuation::kFlagSafeState;
  }
}

void GatewayCore::status(bus::GatewayStatus& out) const noexcept {
  out.stale_commands = 0;
  out.invalid_commands = invalid_unknown_finger_;
  out.deadline_misses = 0;
  out.liveliness_losses = 0;
  out.clamped_commands = 0;
  out.verdicts.fill(0);
  out.verdicts[static_cast<std::size_t>(Verdict::kUnknownFinger)] = invalid_unknown_finger_;
  for (std::size_t f = 0; f < kFingers; ++f) {
    const FingerSlot& s = fingers_[f];
    out.safe_transitions[f] = s.n.safe_transitions;
    out.rejected[f] = s.n.invalid + s.n.stale;
    for (std::size_t v = 0; v < kVerdictCount; ++v) out.verdicts[v] += s.n.verdicts[v];
    out.mode[f] = static_cast<std::uint8_t>(config_.active[f] ? s.fsm.mode() : FingerMode::kOff);
    out.stale_commands += s.n.stale;
    out.invalid_commands += s.n.invalid;
    out.deadline_misses += s.n.deadline_misses;
    out.liveliness_losses += s.n.liveliness_losses;
    out.clamped_commands += s.n.clamped;
  }
}

}  // namespace digitus::gateway
