#include "digitus/gateway/gateway_node.hpp"

#include <chrono>
#include <cstdio>
#include <set>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/gateway/ability_hand_backend.hpp"

namespace digitus::gateway {
namespace {

class SimBackend final : public PlantBackend {
 public:
  SimBackend(bus::Participant& p, node::Executor& exec)
      : encoder_(p, exec.input(bus::ReaderOptions<bus::EncoderSample>{})), actuation_(p) {}
  std::uint64_t last_receive_ns() const noexcept override { return encoder_.last_receive_ns(); }
  bool take_encoder(bus::EncoderSample& out) noexcept override { return encoder_.take_new(out); }
  bus::WriteStatus send(const bus::Actuation& a) noexcept override { return actuation_.write(a); }
  std::uint64_t received() const noexcept override { return encoder_.received(); }

 private:
  bus::Reader<bus::EncoderSample> encoder_;
  bus::Writer<bus::Actuation> actuation_;
};

std::string where(const std::string& path, const YAML::Node& n, const std::string& key) {
  return "'" + path + "' line " + std::to_string(n.Mark().line + 1) + ", key '" + key + "'";
}
template <class T>
T get(const std::string& path, const YAML::Node& n, const std::string& key) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError("gateway config " + where(path, n, key) + ": wrong type");
  }
}
std::size_t finger_index(const std::string& name, const std::string& w) {
  for (std::size_t f = 0; f < kFingers; ++f)
    if (bus::finger_name(static_cast<std::uint8_t>(f)) == name) return f;
  throw ConfigError("gateway config " + w + ": unknown finger '" + name +
                    "'; allowed: thumb, index, middle, ring, little, thumb_abduction");
}

}  // namespace

std::unique_ptr<PlantBackend> make_sim_backend(bus::Participant& p, node::Executor& exec) {
  return std::make_unique<SimBackend>(p, exec);
}

BackendKind parse_backend(const std::string& s) {
  if (s == "sim") return BackendKind::kSim;
  if (s == "ability-hand") return BackendKind::kAbilityHand;
  throw ConfigError("backend '" + s + "' is unknown; allowed: sim, ability-hand");
}
const char* to_string(BackendKind k) { return k == BackendKind::kSim ? "sim" : "ability-hand"; }

void apply_backend_calibration(BackendKind k, GatewayConfig& c,
                               const std::array<bool, kFingers>& calibrated_in_file) {
  if (k != BackendKind::kAbilityHand) return;
  for (std::size_t f = 0; f < kFingers; ++f)
    if (!calibrated_in_file[f]) c.deg_per_count[f] = ahand::kDegPerPositionUnit;
}

void validate_node_options(const GatewayConfig& c, const GatewayNodeOptions& o) {
  if (o.backend != BackendKind::kAbilityHand) return;
  validate_device(o.hand.device);
  validate_baud(o.hand.baud);
  validate_address(o.hand.address);
  validate_reply_variant(o.hand.reply_variant);
  if (c.mode != ClockMode::kWall)
    throw ConfigError("mode: the ability-hand backend needs 'wall' (a real hand does not wait "
                      "for lockstep)");
}

std::unique_ptr<PlantBackend> make_backend(const GatewayConfig& c, const GatewayNodeOptions& o,
                                           node::Executor& exec) {
  if (o.backend != BackendKind::kAbilityHand) return nullptr;
  AbilityHandOptions h;
  h.device = o.hand.device;
  h.baud = o.hand.baud;
  h.address = o.hand.address;
  h.reply_variant = o.hand.reply_variant;
  h.stuffing = o.hand.stuffing;
  // The plant's deadline is the controllers' one, unless the link has its own budget.
  h.link_timeout_ts = o.hand.link_timeout_ts > 0 ? o.hand.link_timeout_ts : c.deadline_ts;
  auto b = std::make_unique<AbilityHandBackend>(h, c.ts_s, &exec);
  b->start();
  return b;
}

void load_gateway_config(const std::string& path, GatewayConfig& c, GatewayNodeOptions& o,
                         const std::string& backend, std::array<bool, kFingers>* calibrated) {
  const YAML::Node root = node::load_yaml(path);
  node::yaml_check_node_keys(
      root,
      {"mode", "ts", "fingers", "duty_limit_pct", "rate_limit_pct_per_tick", "joint_guard",
       "deadline_ts", "lockstep_deadline_s", "startup_grace_s", "recover_count",
       "cpu_stall_credit_s", "status_period_s", "name", "calibration", "backend", "ability_hand"},
      path);
  std::array<bool, kFingers> in_file{};
  struct Finish {  // the backend's calibration defaults, once the backend is known
    GatewayConfig& c;
    GatewayNodeOptions& o;
    const std::string& flag;
    std::array<bool, kFingers>& in_file;
    std::array<bool, kFingers>* out;
    void operator()() const {
      if (!flag.empty()) o.backend = parse_backend(flag);
      apply_backend_calibration(o.backend, c, in_file);
      if (out != nullptr) *out = in_file;
    }
  } finish{c, o, backend, in_file, calibrated};
  if (!root || root.IsNull()) {
    finish();
    return;
  }
  if (const YAML::Node v = root["backend"]) {
    try {
      o.backend = parse_backend(get<std::string>(path, v, "backend"));
    } catch (const ConfigError& e) {
      throw ConfigError("gateway config " + where(path, v, "backend") + ": " + e.what());
    }
  }
  if (const YAML::Node h = root["ability_hand"]) {
    if (!h.IsMap())
      throw ConfigError(
          "gateway config " + where(path, h, "ability_hand") +
          ": must be a map {device, baud, address, reply, stuffing, link_timeout_ts}");
    node::yaml_check_keys(h, {"device", "baud", "address", "reply", "stuffing", "link_timeout_ts"},
                          path);
    // Each field through the validator its flag uses too.
    auto field = [&](const char* key, auto&& apply) {
      if (const YAML::Node v = h[key]) {
        try {
          apply(v);
        } catch (const ConfigError& e) {
          throw ConfigError("gateway config " + where(path, v, std::string("ability_hand.") + key) +
                            ": " + e.what());
        }
      }
    };
    field("device", [&](const YAML::Node& v) {
      o.hand.device = get<std::string>(path, v, "ability_hand.device");
      validate_device(o.hand.device);
    });
    field("baud", [&](const YAML::Node& v) {
      o.hand.baud = get<int>(path, v, "ability_hand.baud");
      validate_baud(o.hand.baud);
    });
    field("address", [&](const YAML::Node& v) {
      o.hand.address = parse_address(get<std::string>(path, v, "ability_hand.address"));
    });
    field("reply", [&](const YAML::Node& v) {
      o.hand.reply_variant = get<int>(path, v, "ability_hand.reply");
      validate_reply_variant(o.hand.reply_variant);
    });
    field("link_timeout_ts", [&](const YAML::Node& v) {
      o.hand.link_timeout_ts = get<double>(path, v, "ability_hand.link_timeout_ts");
      const double t = o.hand.link_timeout_ts;
      if (!(t == 0 || (t >= 1 && t <= 100)))
        throw ConfigError("allowed 1..100 sample periods, or 0: deadline_ts");
    });
    field("stuffing", [&](const YAML::Node& v) {
      // YAML 1.1 reads a bare on/off as a boolean; both spellings are taken.
      bool b = true;
      if (YAML::convert<bool>::decode(v, b))
        o.hand.stuffing = b;
      else
        o.hand.stuffing = parse_stuffing(get<std::string>(path, v, "ability_hand.stuffing"));
    });
  }
  std::string mode;
  node::yaml_get(root, "mode", mode, path);
  if (!mode.empty()) {
    try {
      c.mode = parse_clock_mode(mode);
    } catch (const ConfigError& e) {
      throw ConfigError("gateway config " + where(path, root["mode"], "mode") + ": " + e.what());
    }
  }
  node::yaml_get(root, "ts", c.ts_s, path);
  node::yaml_get(root, "duty_limit_pct", c.duty_limit_pct, path);
  node::yaml_get(root, "rate_limit_pct_per_tick", c.rate_limit_pct_per_tick, path);
  node::yaml_get(root, "joint_guard", c.joint_guard, path);
  node::yaml_get(root, "deadline_ts", c.deadline_ts, path);
  node::yaml_get(root, "startup_grace_s", c.startup_grace_s, path);
  node::yaml_get(root, "lockstep_deadline_s", c.lockstep_deadline_s, path);
  node::yaml_get(root, "recover_count", c.recover_count, path);
  node::yaml_get(root, "cpu_stall_credit_s", c.cpu_stall_credit_s, path);
  node::yaml_get(root, "status_period_s", o.status_period_s, path);
  node::yaml_get(root, "name", o.name, path);
  if (const YAML::Node v = root["fingers"]) {
    if (!v.IsSequence())
      throw ConfigError("gateway config " + where(path, v, "fingers") +
                        ": must be a list of finger names");
    c.active.fill(false);
    for (const auto& e : v)
      c.active[finger_index(get<std::string>(path, e, "fingers"), where(path, e, "fingers"))] =
          true;
  }
  if (const YAML::Node v = root["calibration"]) {
    if (!v.IsMap())
      throw ConfigError("gateway config " + where(path, v, "calibration") +
                        ": must be a map finger -> {deg_per_count, min_deg, max_deg}");
    for (const auto& fk : v) {
      const std::size_t f =
          finger_index(fk.first.as<std::string>(), where(path, fk.first, "calibration"));
      node::yaml_check_keys(fk.second, {"deg_per_count", "min_deg", "max_deg"}, path);
      in_file[f] = static_cast<bool>(fk.second["deg_per_count"]);
      node::yaml_get(fk.second, "deg_per_count", c.deg_per_count[f], path);
      node::yaml_get(fk.second, "min_deg", c.min_deg[f], path);
      node::yaml_get(fk.second, "max_deg", c.max_deg[f], path);
    }
  }
  if (!(o.status_period_s > 0.0 && o.status_period_s <= 10.0))
    throw ConfigError("gateway config '" + path +
                      "': 'status_period_s' out of range; allowed: (0, 10] s");
  finish();
  try {
    c.validate();  // validate_node_options: by the caller, after the flags (--device)
  } catch (const ConfigError& e) {
    throw ConfigError("'" + path + "': " + e.what());
  }
}

std::string to_yaml(const GatewayConfig& c, const GatewayNodeOptions& o) {
  std::ostringstream s;
  s << "# digitus-gateway effective configuration\n";
  s << "name: " << o.name << "\nmode: " << to_string(c.mode) << "\nts: " << c.ts_s << "\n";
  s << "fingers: [";
  bool first = true;
  for (std::size_t f = 0; f < kFingers; ++f)
    if (c.active[f]) {
      s << (first ? "" : ", ") << bus::finger_name(static_cast<std::uint8_t>(f));
      first = false;
    }
  s << "]\nduty_limit_pct: " << c.duty_limit_pct
    << "\nrate_limit_pct_per_tick: " << c.rate_limit_pct_per_tick
    << "\njoint_guard: " << (c.joint_guard ? "true" : "false") << "\ndeadline_ts: " << c.deadline_ts
    << "\nlockstep_deadline_s: " << c.lockstep_deadline_s
    << "\nstartup_grace_s: " << c.startup_grace_s << "\nrecover_count: " << c.recover_count
    << "\ncpu_stall_credit_s: " << c.cpu_stall_credit_s
    << "\nstatus_period_s: " << o.status_period_s << "\nbackend: " << to_string(o.backend);
  if (o.backend == BackendKind::kAbilityHand)
    s << "\nability_hand: {device: '" << o.hand.device << "', baud: " << o.hand.baud
      << ", address: " << o.hand.address << ", reply: " << o.hand.reply_variant
      << ", stuffing: " << (o.hand.stuffing ? "on" : "off")
      << ", link_timeout_ts: " << o.hand.link_timeout_ts << "}";
  s << "\ncalibration:\n";
  for (std::size_t f = 0; f < kFingers; ++f)
    s << "  " << bus::finger_name(static_cast<std::uint8_t>(f))
      << ": {deg_per_count: " << c.deg_per_count[f] << ", min_deg: " << c.min_deg[f]
      << ", max_deg: " << c.max_deg[f] << "}\n";
  return s.str();
}

namespace {
template <class Queue, class Lost>
bus::ReaderOptions<bus::MotorCommand> command_opts(double ts, Queue* q, Lost* lost,
                                                   std::atomic<std::uint64_t>* overflow) {
  bus::ReaderOptions<bus::MotorCommand> o;
  // Every command is validated and counted, none is skipped: queued with its receive time
  // and its writer.
  o.on_sample = [q](const bus::MotorCommand& m, const bus::SampleInfo& i) {
    (void)q->push({m, i.rx_ns, i.writer});
  };
  // Keep-last 16 per instance (history is not a request-offered policy): a burst of commands
  // on one finger is validated and counted, not overwritten in the DDS cache.
  o.qos = bus::topic_qos(bus::TypeId::kMotorCommand, ts);
  o.qos->depth = 16;
  // The event names the writer that is no longer alive: the fingers it owns go SAFE.
  o.on_status = [lost, overflow](const bus::StatusEvent& e) {
    if (e.kind == bus::StatusKind::kLivelinessChanged && e.alive_change < 0 &&
        !lost->push(e.writer))
      overflow->fetch_add(1, std::memory_order_relaxed);
  };
  return o;
}
node::ExecutorOptions executor_options(const GatewayConfig& c, const GatewayNodeOptions& o,
                                       node::Dispatch d) {
  node::ExecutorOptions e;
  e.name = o.name.size() <= 31 ? o.name : "gateway";
  e.status_period_s = o.status_period_s;
  e.max_sleep_s = c.ts_s / 4;  // deadline checks at least 4 times per Ts
  e.dispatch = d;
  return e;
}
}  // namespace

GatewayNode::GatewayNode(bus::Participant& p, const GatewayConfig& config,
                         GatewayNodeOptions options, std::unique_ptr<PlantBackend> backend,
                         node::Dispatch dispatch)
    : core_(config),
      options_(std::move(options)),
      exec_(p, executor_options(config, options_, dispatch)),
      backend_(backend                                 ? std::move(backend)
               : options_.backend == BackendKind::kSim ? make_sim_backend(p, exec_)
                                                       : make_backend(config, options_, exec_)),
      commands_(p, exec_.input(command_opts(config.ts_s, &command_queue_, &liveliness_lost_,
                                            &liveliness_overflow_))),
      estop_(p, exec_.input(bus::ReaderOptions<bus::EmergencyStop>{})),
      states_(p),
      gw_status_(p) {
  last_mode_.fill(FingerMode::kOff);
  if (config.cpu_stall_credit_s > 0 && config.mode == ClockMode::kWall) {
    cpu_watch_ =
        std::make_unique<node::StallWatch>(node::StallWatchOptions::for_deadlines(config.ts_s));
    cpu_watch_->start();
    const double period_us = cpu_watch_->options().period_s * 1e6;
    if (cpu_watch_->conclusive()) {
      node::logf("[%s] CPU watch: a SCHED_FIFO 99 thread on each of %d CPUs every %.0f us; a "
                 "tick's deadline gets up to %.1f ms more for time a CPU did not run\n",
                 options_.name.c_str(), cpu_watch_->cpus(), period_us,
                 config.cpu_stall_credit_s * 1e3);
    } else {
      cpu_watch_.reset();
      node::logf("[%s] CPU watch NOT started: SCHED_FIFO 99 not permitted (root or RLIMIT_RTPRIO "
                 "99 needed); the deadlines get no credit for time a CPU did not run\n",
                 options_.name.c_str());
    }
  }
  if (backend_->owns_clock()) {
    clock_ = std::make_unique<bus::Writer<bus::SimClock>>(p);
    actuation_mirror_ = std::make_unique<bus::Writer<bus::Actuation>>(p);
  }
  if (backend_->provides_touch()) touch_ = std::make_unique<bus::Writer<bus::HandTouch>>(p);
  exec_.set_ready([this] { return inputs_received() != seen_inputs_; });
  exec_.set_step([this](const node::StepContext& c) {
    seen_inputs_ = inputs_received();
    spin_once(c.now_ns);
    return true;
  });
  exec_.set_status([this](bus::NodeStatus& n) { fill_status(n); });
}

GatewayNode::~GatewayNode() = default;

std::uint64_t GatewayNode::inputs_received() const noexcept {
  return backend_->received() + commands_.received() + estop_.received();
}

void GatewayNode::note_miss(const bus::MotorCommand& c, Verdict v, bool had_tick,
                            std::uint64_t prev_tick, std::uint64_t now_ns) noexcept {
  // The gateway's side of a deadline miss (a tick not commanded within Ts, the launcher's
  // measure: docs/realtime.md), so that its dump joins the late node's in the incident: a
  // command that came after the next tick's sample (late, or too late to apply), and ticks
  // the owner never commanded (a gap between its admitted commands).
  const std::string_view finger = bus::finger_name(c.finger);
  char cause[48];
  if ((accepted(v) && c.tick < core_.tick()) ||
      (v == Verdict::kStale && !(had_tick && c.tick <= prev_tick))) {
    std::snprintf(cause, sizeof cause, "late %.*s", static_cast<int>(finger.size()), finger.data());
    exec_.recorder().incident(c.tick, cause, now_ns);
  }
  if (accepted(v) && had_tick && c.tick > prev_tick + 1) {
    std::snprintf(cause, sizeof cause, "no command %.*s x%llu", static_cast<int>(finger.size()),
                  finger.data(), static_cast<unsigned long long>(c.tick - prev_tick - 1));
    exec_.recorder().incident(prev_tick + 1, cause, now_ns);
  }
}

void GatewayNode::send_actuation(std::uint64_t now_ns) noexcept {
  bus::Actuation a;
  core_.actuation(a);
  a.stamp_ns = now_ns;
  a.seq = ++actuation_seq_;
  if (backend_->send(a) == bus::WriteStatus::kOk) ++actuations_sent_;
  if (actuation_mirror_) (void)actuation_mirror_->write(a);
  exec_.recorder().mark(a.tick, node::Hop::kActuationWritten, node::now_ns());
  if (!latency_taken_) {
    latency_taken_ = true;
    latency_.add(static_cast<double>(node::now_ns() - state_sent_ns_) / 1e3);
  }
}

void GatewayNode::spin_once(std::uint64_t now_ns) noexcept {
  const bool lockstep = core_.config().mode == ClockMode::kLockstep;
  bool changed = false;
  // First: a gap since the last step (the executor steps at least every Ts/4) is time this
  // gateway did not run; no deadline counts it (GatewayCore::watching, docs/gateway.md).
  if (const std::uint64_t gap = core_.watching(now_ns);
      options_.verbose &&
      static_cast<double>(gap) > core_.config().deadline_ts * core_.config().ts_s * 1e9)
    node::logf("[%s] did not run for %.1f ms before tick %llu's step (off the CPU or a machine "
               "stall): the deadlines do not count it\n",
               options_.name.c_str(), static_cast<double>(gap) / 1e6,
               static_cast<unsigned long long>(core_.tick()));
  // Then the time a CPU did not run (its SCHED_FIFO 99 watch thread overdue): a controller
  // on it was stopped too (GatewayCore::credit_stall).
  if (cpu_watch_)
    cpu_watch_->not_running(now_ns, [this](int, std::uint64_t from, std::uint64_t to) {
      (void)core_.credit_stall(from, to);
    });
  bus::EmergencyStop es;
  if (estop_.take_new(es)) {
    core_.on_estop(es.engaged);
    changed = true;
    if (options_.verbose)
      node::logf("[%s] emergency stop %s (%s: %s)\n", options_.name.c_str(),
                 es.engaged ? "ENGAGED" : "released", es.source.c_str(), es.reason.c_str());
  }
  node::FlightRecorder& fr = exec_.recorder();
  bus::EncoderSample enc;
  if (backend_->take_encoder(enc)) {
    const bool repeat = core_.has_tick() && enc.tick == core_.tick();
    // A new tick: the work of the previous one (its commands, its actuation) is done.
    if (!repeat && core_.has_tick()) exec_.end_tick(core_.tick());
    if (const std::uint64_t rx = backend_->last_receive_ns(); rx != 0)
      fr.mark(enc.tick, node::Hop::kEncoderReceived, rx);
    fr.mark(enc.tick, node::Hop::kStepStart, now_ns);
    if (core_.on_encoder(enc, now_ns, state_buf_)) {
      backend_->refine_states(state_buf_);  // e.g. the hand's own velocity, over-limit bits
      if (!repeat)
        for (std::size_t f = 0; f < kFingers; ++f) over_limit_ticks_[f] += state_buf_[f].over_limit;
      if (repeat && lockstep && sent_for_tick_) send_actuation(now_ns);  // the plant missed it
      if (!repeat) {
        sent_for_tick_ = false;
        latency_taken_ = false;
        state_sent_ns_ = now_ns;
      }
      if (clock_ && !repeat) {  // a hardware plant's tick is the stack's clock
        bus::SimClock clk;
        clk.stamp_ns = now_ns;
        clk.seq = ++clock_seq_;
        clk.tick = enc.tick;
        clk.epoch = enc.epoch;
        clk.sim_time_s = static_cast<double>(enc.tick) * core_.config().ts_s;
        (void)clock_->write(clk);
      }
      if (touch_ && !repeat) {  // every tick whose reply carried the touch sensors
        bus::HandTouch t;
        if (backend_->touch(t)) {
          t.stamp_ns = now_ns;
          t.seq = ++touch_seq_;
          t.tick = enc.tick;
          t.epoch = enc.epoch;
          (void)touch_->write(t);
        }
      }
      for (std::size_t f = 0; f < kFingers; ++f) {
        if (!core_.config().active[f]) continue;
        // A repeated tick (a lockstep plant re-announcing while it waits) is forwarded only
        // for fingers whose command for it is not in; their controller answers it with the
        // command it sent (lost on the way, e.g. written before this reader had matched its
        // writer) and never steps a tick twice (FingerNode::collect).
        if (repeat && core_.ownership(f).has_tick() && core_.ownership(f).last_tick() == enc.tick)
          continue;
        // The tick's states leave together: one message and one wake-up per controller
        // process (Writer::Send::kBatch).
        (void)states_.write(state_buf_[f], bus::Writer<bus::FingerState>::Send::kBatch);
      }
      states_.flush();
      fr.mark(enc.tick, node::Hop::kStateWritten, node::now_ns());
    }
  }
  RxCommand rc;
  while (command_queue_.pop(rc)) {
    const bus::MotorCommand& c = rc.msg;
    fr.mark(c.tick, node::Hop::kCommandReceived, rc.rx_ns);
    const bool known = c.finger < kFingers;
    const bool had_tick = known && core_.ownership(c.finger).has_tick();
    const std::uint64_t prev_tick = had_tick ? core_.ownership(c.finger).last_tick() : 0;
    const Verdict v = core_.on_command(c, now_ns, rc.writer);
    if (known) note_miss(c, v, had_tick, prev_tick, now_ns);
    if (v == Verdict::kAccepted) changed = true;
    if (!accepted(v) && options_.verbose &&
        (rejections_logged_++ < 10 || rejections_logged_ % 1000 == 0))
      node::logf("[%s] rejected command finger %u tick %llu seq %llu duty %g: %s\n",
                 options_.name.c_str(), static_cast<unsigned>(c.finger),
                 static_cast<unsigned long long>(c.tick), static_cast<unsigned long long>(c.seq),
                 c.duty_pct, to_string(v));
  }
  std::uint64_t lost_writer = 0;
  while (liveliness_lost_.pop(lost_writer)) {
    // A writer that owns no finger (a controller that never got one, or the old writer of
    // a finger taken over since) changes nothing; counted in the status text.
    if (const int owned = core_.on_liveliness_lost(lost_writer); owned == 0) {
      ++liveliness_unowned_;
      if (options_.verbose)
        node::logf("[%s] a command writer that owns no finger lost liveliness (%llu so far)\n",
                   options_.name.c_str(), static_cast<unsigned long long>(liveliness_unowned_));
    } else if (lockstep && options_.verbose) {
      node::logf("[%s] the command writer of %d finger(s) lost liveliness: counted; lockstep "
                 "keeps no wall time, its deadline (%g s) decides\n",
                 options_.name.c_str(), owned, core_.config().lockstep_deadline_s);
    }
    changed = true;
  }
  if (liveliness_overflow_.exchange(0, std::memory_order_acq_rel) > 0) {
    // More losses than the queue held: which writers is unknown, so every owner is taken
    // as lost (fail safe).
    for (std::size_t f = 0; f < kFingers; ++f)
      (void)core_.on_liveliness_lost(core_.ownership(f).owner_writer());
    changed = true;
  }
  // The plant link (a hardware backend): lost -> every ACTIVE finger SAFE at once; back ->
  // they recover as after any SAFE episode (recover_count fresh ticks: the hysteresis).
  if (const bool ok = backend_->link_ok(now_ns); ok != link_ok_) {
    link_ok_ = ok;
    if (!ok) {
      ++plant_losses_;
      const int n = core_.on_plant_lost();
      fr.incident(core_.tick(), "plant link lost", now_ns);
      changed = true;
      if (options_.verbose)
        node::logf("[%s] plant link LOST (%d fingers SAFE)\n", options_.name.c_str(), n);
    } else if (options_.verbose) {
      node::logf("[%s] plant link back\n", options_.name.c_str());
    }
  }
  if (core_.check_deadlines(now_ns) > 0) changed = true;
  bool mode_changed = false;
  for (std::size_t f = 0; f < kFingers; ++f) {
    if (core_.mode(f) != last_mode_[f]) {
      mode_changed = true;
      if (options_.verbose)
        node::logf("[%s] finger %s: mode %u -> %u (cause %s) at tick %llu\n", options_.name.c_str(),
                   bus::finger_name(static_cast<std::uint8_t>(f)).data(),
                   static_cast<unsigned>(last_mode_[f]), static_cast<unsigned>(core_.mode(f)),
                   to_string(core_.safe_cause(f)), static_cast<unsigned long long>(core_.tick()));
      if (core_.mode(f) == FingerMode::kSafe) {
        char cause[48];
        std::snprintf(cause, sizeof cause, "safe %s %s",
                      bus::finger_name(static_cast<std::uint8_t>(f)).data(),
                      to_string(core_.safe_cause(f)));
        fr.incident(core_.tick(), cause, now_ns);
      }
      last_mode_[f] = core_.mode(f);
      changed = true;
    }
  }
  if (lockstep) {
    if (!sent_for_tick_ && core_.ready(now_ns)) {
      send_actuation(now_ns);
      sent_for_tick_ = true;
    }
  } else if (changed && core_.has_tick()) {
    send_actuation(now_ns);  // wall: every accepted command goes out at once (lowest latency)
  }
  // Periodically, and at once when a finger changes mode: at 1 kHz a SAFE episode can end
  // within milliseconds, and an observer sampling every 0.1 s saw 6 of 34 (docs/gateway.md).
  if (now_ns >= next_status_ns_ || mode_changed) {
    publish_gateway_status(now_ns);
    next_status_ns_ = now_ns + static_cast<std::uint64_t>(options_.status_period_s * 1e9);
  }
}

void GatewayNode::publish_gateway_status(std::uint64_t now_ns) noexcept {
  bus::GatewayStatus g;
  core_.status(g);
  g.over_limit = over_limit_ticks_;  // the plant's report, not a verdict of the core
  g.stamp_ns = now_ns;
  g.seq = ++status_seq_;
  (void)gw_status_.write(g);
}

void GatewayNode::fill_status(bus::NodeStatus& n) noexcept {
  bus::GatewayStatus g;
  core_.status(g);
  n.deadline_misses = g.deadline_misses;
  bool any_safe = false;
  for (std::size_t f = 0; f < kFingers; ++f) any_safe |= core_.mode(f) == FingerMode::kSafe;
  n.mode = core_.estop() || any_safe ? bus::NodeStatus::kDegraded : bus::NodeStatus::kRunning;
  char text[128];
  char link[64];
  backend_->describe(link, sizeof link);
  std::snprintf(text, sizeof text, "tick %llu invalid %llu stale %llu deadline %llu%s%s%s",
                static_cast<unsigned long long>(core_.tick()),
                static_cast<unsigned long long>(g.invalid_commands),
                static_cast<unsigned long long>(g.stale_commands),
                static_cast<unsigned long long>(g.deadline_misses), core_.estop() ? " ESTOP" : "",
                link[0] != '\0' ? " " : "", link);
  (void)n.text.assign(text);
}

int GatewayNode::run(const node::StopFlag& stop) {
  (void)exec_.run(stop);
  {
    const auto lk = exec_.lock();
    publish_gateway_status(node::now_ns());
  }
  const node::StepStats::Summary l = latency_.summary();
  const node::StepStats::Summary st = exec_.step_stats().summary();
  node::logf(
      "[%s] stopped at tick %llu: actuations %llu, state->actuation p50 %.1f us p99 %.1f "
      "us max %.1f us (last %llu ticks); loop step p50 %.1f us p99 %.1f us; not running "
      "(a gap > Ts/2 between steps) %llu times, longest gap %.1f ms, %.1f ms not counted by "
      "the deadlines; CPU stalls credited %llu times, %.1f ms\n",
      options_.name.c_str(), static_cast<unsigned long long>(core_.tick()),
      static_cast<unsigned long long>(actuations_sent_), l.median_us, l.p99_us, l.max_us,
      static_cast<unsigned long long>(l.count < 65536 ? l.count : 65536), st.median_us, st.p99_us,
      static_cast<unsigned long long>(core_.blind_gaps()),
      static_cast<double>(core_.longest_gap_ns()) / 1e6,
      static_cast<double>(core_.blind_ns()) / 1e6,
      static_cast<unsigned long long>(core_.cpu_stalls()),
      static_cast<double>(core_.cpu_stall_ns()) / 1e6);
  return 0;
}

}  // namespace digitus::gateway
