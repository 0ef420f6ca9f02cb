#include "digitus/plant/plant_node.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <unistd.h>

#include "digitus/common/error.hpp"
#include "digitus/plant_sim/params.hpp"

namespace digitus::plant {
namespace {

std::string where(const std::string& path, const YAML::Node& n, const std::string& key) {
  return "plant config '" + path + "' line " + std::to_string(n.Mark().line + 1) + ", key '" + key +
         "'";
}
template <class T>
T get(const std::string& path, const YAML::Node& n, const std::string& key) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where(path, n, key) + ": wrong type");
  }
}

}  // namespace

void PlantConfig::validate() const {
  auto need = [](bool ok, const std::string& field, const std::string& allowed) {
    if (!ok) throw ConfigError("plant config: '" + field + "' out of range; allowed: " + allowed);
  };
  need(std::isfinite(ts_s) && ts_s >= 1e-4 && ts_s <= 1.0, "ts", "0.0001..1 s");
  need(std::isfinite(duration_s) && duration_s >= 0, "duration_s", ">= 0 s (0: no limit)");
  need(hold_ticks >= 1 && hold_ticks <= 1000, "hold_ticks", "1..1000");
  need(std::isfinite(status_period_s) && status_period_s > 0 && status_period_s <= 10,
       "status_period_s", "(0, 10] s");
  need(std::isfinite(lockstep_announce_s) && lockstep_announce_s > 0 && lockstep_announce_s <= 10,
       "lockstep_announce_s", "(0, 10] s");
  need(std::isfinite(startup_wait_s) && startup_wait_s >= 0 && startup_wait_s <= 600,
       "startup_wait_s", "0..600 s");
  for (double d : initial_deg) need(std::isfinite(d), "initial_deg", "finite angles");
}

PlantConfig load_plant_config(const std::string& path) {
  PlantConfig c;
  const YAML::Node root = node::load_yaml(path);
  node::yaml_check_node_keys(
      root,
      {"mode", "ts", "ticks", "duration_s", "hand", "seed", "initial_deg", "log", "fingers",
       "hold_ticks", "status_period_s", "lockstep_announce_s", "startup_wait_s", "name"},
      path);
  if (!root || root.IsNull()) return c;
  std::string mode;
  node::yaml_get(root, "mode", mode, path);
  if (!mode.empty()) {
    if (mode != "wall" && mode != "lockstep")
      throw ConfigError(where(path, root["mode"], "mode") + ": '" + mode +
                        "' unknown; allowed: wall, lockstep");
    c.mode = mode == "wall" ? ClockMode::kWall : ClockMode::kLockstep;
  }
  node::yaml_get(root, "ts", c.ts_s, path);
  node::yaml_get(root, "ticks", c.ticks, path);
  node::yaml_get(root, "duration_s", c.duration_s, path);
  node::yaml_get(root, "hand", c.hand_file, path);
  node::yaml_get(root, "seed", c.seed, path);
  if (const YAML::Node v = root["initial_deg"]) {  // one angle for all, or six
    if (v.IsSequence()) {
      if (v.size() != kFingers)
        throw ConfigError(where(path, v, "initial_deg") + ": needs 6 values or one");
      for (std::size_t i = 0; i < kFingers; ++i)
        c.initial_deg[i] = get<double>(path, v[i], "initial_deg");
    } else {
      c.initial_deg.fill(get<double>(path, v, "initial_deg"));
    }
  }
  node::yaml_get(root, "log", c.log_path, path);
  if (const YAML::Node v = root["fingers"]) {
    if (!v.IsSequence())
      throw ConfigError(where(path, v, "fingers") + ": must be a list of finger names");
    c.logged.fill(false);
    for (const auto& e : v) {
      try {
        c.logged[plant_sim::finger_id(get<std::string>(path, e, "fingers"))] = true;
      } catch (const ConfigError& err) {
        throw ConfigError(where(path, e, "fingers") + ": " + err.what());
      }
    }
  }
  node::yaml_get(root, "hold_ticks", c.hold_ticks, path);
  node::yaml_get(root, "status_period_s", c.status_period_s, path);
  node::yaml_get(root, "lockstep_announce_s", c.lockstep_announce_s, path);
  node::yaml_get(root, "startup_wait_s", c.startup_wait_s, path);
  node::yaml_get(root, "name", c.name, path);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError("'" + path + "': " + e.what());
  }
  return c;
}

std::string to_yaml(const PlantConfig& c) {
  std::ostringstream s;
  s << "# digitus-plant effective configuration\nname: " << c.name
    << "\nmode: " << (c.mode == ClockMode::kWall ? "wall" : "lockstep") << "\nts: " << c.ts_s
    << "\nticks: " << c.ticks << "\nduration_s: " << c.duration_s << "\nhand: \"" << c.hand_file
    << "\"\nseed: " << c.seed << "\ninitial_deg: [";
  for (std::size_t i = 0; i < kFingers; ++i) s << (i ? ", " : "") << c.initial_deg[i];
  s << "]\nlog: \"" << c.log_path << "\"\nfingers: [";
  bool first = true;
  for (std::size_t i = 0; i < kFingers; ++i)
    if (c.logged[i]) {
      s << (first ? "" : ", ") << plant_sim::kFingerNames[i];
      first = false;
    }
  s << "]\nhold_ticks: " << c.hold_ticks << "\nstatus_period_s: " << c.status_period_s
    << "\nlockstep_announce_s: " << c.lockstep_announce_s
    << "\nstartup_wait_s: " << c.startup_wait_s << "\n";
  return s.str();
}

// ---------------------------------------------------------------------------------------------

namespace {
std::uint32_t draw_epoch() {
  std::random_device rd;  // a session id, not a secret: distinct across restarts is enough
  std::uint32_t e = 0;
  while (e == 0) e = rd();
  return e;
}
}  // namespace

PlantCore::PlantCore(const PlantConfig& config, const plant_sim::HandParams& hand,
                     std::uint32_t epoch)
    : config_(config), hand_(hand, config.seed), epoch_(epoch != 0 ? epoch : draw_epoch()) {
  config_.validate();
  hand_.reset(config_.initial_deg);
}

const char* PlantCore::csv_header() noexcept {
  return "t,finger,setpoint,position,duty,current,energy";
}

void PlantCore::sample(bus::EncoderSample& enc, bus::SimClock& clock,
                       std::uint64_t now_ns) const noexcept {
  const auto counts = hand_.encoder_counts();
  const auto current = hand_.current_a();
  enc.stamp_ns = now_ns;
  enc.tick = tick_;
  enc.epoch = epoch_;
  for (std::size_t f = 0; f < kFingers; ++f) {
    enc.counts[f] = static_cast<std::int32_t>(counts[f]);
    enc.current_a[f] = current[f];
  }
  clock.stamp_ns = now_ns;
  clock.tick = tick_;
  clock.epoch = epoch_;
  clock.sim_time_s = static_cast<double>(tick_) * config_.ts_s;
}

bool PlantCore::offer_at(const bus::Actuation& a, double frac) noexcept {
  const bool wall = config_.mode == ClockMode::kWall;
  const bool fresh = a.tick == tick_ || (wall && tick_ > 0 && a.tick + 1 == tick_);
  if (a.epoch != epoch_ || !fresh || a.tick > tick_ || (has_applied_ && a.tick < applied_tick_)) {
    // An Actuation for tick j < k-1 (or an older one than applied), or for another session
    // (a gateway still answering the plant before a restart), is never applied.
    ++stale_;
    return false;
  }
  frac = std::isfinite(frac) ? std::min(std::max(frac, 0.0), 1.0) : 0.0;
  if (frac > 0.0 && n_switches_ < switches_.size() &&
      (n_switches_ == 0 || frac >= switches_[n_switches_ - 1].frac)) {
    switches_[n_switches_++] = {frac, duty_};  // the old duties held until the arrival
  }
  for (std::size_t f = 0; f < kFingers; ++f)
    duty_[f] = std::isfinite(a.duty_pct[f]) ? a.duty_pct[f] : 0.0;
  has_applied_ = true;
  applied_tick_ = a.tick;
  if (a.tick == tick_) have_k_ = true;
  return true;
}

void PlantCore::set_window(const bus::TrajectoryWindow& w) noexcept {
  if (w.finger >= kFingers) return;
  if (has_window_[w.finger] && w.tick < windows_[w.finger].tick) return;
  windows_[w.finger] = w;
  has_window_[w.finger] = true;
}

void PlantCore::step(std::FILE* log) noexcept {
  if (config_.mode == ClockMode::kWall &&
      (!has_applied_ || tick_ >= applied_tick_ + static_cast<std::uint64_t>(config_.hold_ticks))) {
    if (has_applied_ && duty_ != std::array<double, kFingers>{}) ++holds_expired_;
    duty_.fill(0.0);  // no gateway: do not hold an old duty for ever
    n_switches_ = 0;
  }
  if (log != nullptr) {
    const double t = static_cast<double>(tick_) * config_.ts_s;
    const auto current = hand_.current_a();
    for (std::size_t f = 0; f < kFingers; ++f) {
      if (!config_.logged[f]) continue;
      double sp = std::nan("");
      const bus::TrajectoryWindow& w = windows_[f];
      if (has_window_[f] && w.tick <= tick_ && tick_ - w.tick < w.setpoints_deg.size)
        sp = w.setpoints_deg[tick_ - w.tick];
      const plant_sim::Finger& fi = hand_.finger(f);
      if (std::isnan(sp))
        std::fprintf(log, "%.17g,%s,,%.17g,%.17g,%.17g,%.17g\n", t,
                     plant_sim::kFingerNames[f].data(), fi.measured_deg(), duty_[f], current[f],
                     fi.energy_j());
      else
        std::fprintf(log, "%.17g,%s,%.17g,%.17g,%.17g,%.17g,%.17g\n", t,
                     plant_sim::kFingerNames[f].data(), sp, fi.measured_deg(), duty_[f], current[f],
                     fi.energy_j());
    }
  }
  // Zero-order hold of u(k) over [k, k+1) from its arrival (lockstep: the whole interval).
  double from = 0.0;
  for (std::size_t i = 0; i < n_switches_; ++i) {
    const double dt = (switches_[i].frac - from) * config_.ts_s;
    if (dt > 0.0) (void)hand_.step(switches_[i].duty, dt);
    from = switches_[i].frac;
  }
  n_switches_ = 0;
  if (from < 1.0) (void)hand_.step(duty_, (1.0 - from) * config_.ts_s);
  ++tick_;
  have_k_ = false;
}

// ---------------------------------------------------------------------------------------------

namespace {

bus::ReaderOptions<bus::TrajectoryWindow> window_opts() {
  bus::ReaderOptions<bus::TrajectoryWindow> o;
  o.queue_depth = 64;  // one per finger per tick, drained every tick
  return o;
}
plant_sim::HandParams hand_params(const PlantConfig& c) {
  return c.hand_file.empty() ? plant_sim::default_hand_params()
                             : plant_sim::load_hand_params(c.hand_file);
}
}  // namespace

namespace {
node::ExecutorOptions executor_options(const PlantConfig& c, node::Dispatch d) {
  node::ExecutorOptions e;
  e.name = c.name.size() <= 31 ? c.name : "plant";
  e.status_period_s = c.status_period_s;
  const bool wall = c.mode == ClockMode::kWall;
  e.period_s = wall ? c.ts_s : 0.0;  // wall: the tick is the executor's timer
  // A tick later than a whole period: the hand moves on through the ticks it missed and only
  // the newest is published (step()), as a late host reading a real hand gets only its newest
  // sample; catching up would publish a burst of stale ticks that every controller skips.
  e.overrun = node::TimerOverrun::kSkip;
  e.max_sleep_s = wall ? std::min(c.ts_s, 0.05) : c.lockstep_announce_s;
  e.dispatch = d;
  return e;
}
}  // namespace

PlantNode::PlantNode(bus::Participant& p, const PlantConfig& config, node::Dispatch dispatch)
    : config_(config),
      core_(config, hand_params(config)),
      exec_(p, executor_options(config, dispatch)),
      actuation_(p, exec_.input(bus::ReaderOptions<bus::Actuation>{})),
      windows_(p, window_opts()),
      encoder_(p),
      clock_(p) {
  if (!config_.log_path.empty()) {
    log_fd_ = ::open(config_.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd_ < 0)
      throw FileError("plant log '" + config_.log_path +
                      "' cannot be opened for writing: " + std::strerror(errno));
    // 8 MiB: ~9 s of six fingers' rows at 1 kHz before a row would wait for the disk.
    log_sink_ = std::make_unique<node::LogSink>(log_fd_, std::size_t{8} << 20,
                                                node::LogSink::WhenFull::kWait, "plant-csv");
    log_ = node::open_sink_stream(*log_sink_, 64 * 1024);
    std::fprintf(log_, "%s\n", PlantCore::csv_header());
  }
  exec_.set_ready([this] { return ready(); });
  exec_.set_step([this](const node::StepContext& c) { return step(c); });
  exec_.set_status([this](bus::NodeStatus& n) { fill_status(n); });
}

PlantNode::~PlantNode() {
  if (log_ != nullptr) std::fclose(log_);  // the last rows into the sink
  log_sink_.reset();                       // written, the writer thread ended
  if (log_fd_ >= 0) ::close(log_fd_);
}

void PlantNode::publish_tick(std::uint64_t now_ns) noexcept {
  bus::EncoderSample enc;
  bus::SimClock clk;
  core_.sample(enc, clk, now_ns);
  enc.seq = ++seq_;
  clk.seq = seq_;
  (void)clock_.write(clk);
  (void)encoder_.write(enc);
  last_publish_ns_ = now_ns;
  exec_.recorder().mark(enc.tick, node::Hop::kEncoderWritten, node::now_ns());
}

void PlantNode::note_actuation(const bus::Actuation& a) noexcept {
  node::FlightRecorder& fr = exec_.recorder();
  fr.mark(a.tick, node::Hop::kActuationReceived, actuation_.last_receive_ns());
}

void PlantNode::drain_windows() noexcept {
  bus::TrajectoryWindow w;
  while (windows_.take(w)) core_.set_window(w);
}

bool PlantNode::done() const noexcept {
  if (config_.ticks > 0 && core_.tick() >= config_.ticks) return true;
  if (config_.duration_s > 0 &&
      static_cast<double>(core_.tick()) * config_.ts_s >= config_.duration_s - 1e-9)
    return true;
  return false;
}

void PlantNode::fill_status(bus::NodeStatus& n) noexcept {
  n.mode = exec_.stopping() ? bus::NodeStatus::kStopped : bus::NodeStatus::kRunning;
  char text[128];
  std::snprintf(text, sizeof text, "tick %llu stale actuations %llu expired holds %llu",
                static_cast<unsigned long long>(core_.tick()),
                static_cast<unsigned long long>(core_.stale()),
                static_cast<unsigned long long>(core_.holds_expired()));
  (void)n.text.assign(text);
}

bool PlantNode::ready() noexcept {
  // Lockstep: ready when the actuation of the current tick is in; wall: at every actuation
  // (it takes effect from its arrival on).
  if (!have_pending_ && actuation_.take_new(pending_)) {
    have_pending_ = true;
    note_actuation(pending_);
  }
  if (config_.mode == ClockMode::kWall) return have_pending_;
  while (have_pending_) {
    have_pending_ = false;
    if (core_.offer(pending_) && core_.has_actuation_for_tick()) break;
    if (actuation_.take_new(pending_)) {
      have_pending_ = true;
      note_actuation(pending_);
    }
  }
  return started_ && core_.has_actuation_for_tick();
}

void PlantNode::finish_tick() noexcept {
  // Steps the hand over [k, k+1) with the duties held (and switched) during the tick.
  drain_windows();
  core_.step(log_);
}

bool PlantNode::step(const node::StepContext& ctx) noexcept {
  if (config_.mode == ClockMode::kWall) {
    if (ctx.wake == node::Wake::kTimer) {
      node::FlightRecorder& fr = exec_.recorder();
      if (started_) {
        (void)ready();  // takes a new actuation
        if (have_pending_) (void)core_.offer_at(pending_, 1.0);
        have_pending_ = false;
        exec_.end_tick(core_.tick());
        finish_tick();
        // Ticks whose time passed while this one was late: the hand moves on under the duties
        // held (zero-order hold, as a motor driver holds its last duty), no sample published.
        for (std::uint64_t i = 0; i < ctx.skipped_ticks && !done(); ++i) {
          finish_tick();
          ++skipped_ticks_;
        }
      }
      if (done()) {
        exec_.request_stop();
        return true;
      }
      // The tick now starting: k = core_.tick().
      fr.mark(core_.tick(), node::Hop::kTimerWake, ctx.now_ns);
      fr.lateness(core_.tick(), ctx.timer_lateness_ns);
      if (ctx.timer_lateness_ns * 2 > static_cast<std::int64_t>(config_.ts_s * 1e9)) {
        // The executor counts it as an overrun (NodeStatus deadline_misses).
        char cause[48];
        std::snprintf(cause, sizeof cause, "late tick %.1f ms",
                      static_cast<double>(ctx.timer_lateness_ns) * 1e-6);
        fr.incident(core_.tick(), cause, ctx.now_ns);
      }
      if (!started_)  // the grid of every later tick k: this + k Ts (the stack tests use it)
        node::logf("[%s] wall clock: tick 0 due at %llu ns (CLOCK_MONOTONIC), Ts %g s\n",
                   config_.name.c_str(),
                   static_cast<unsigned long long>(ctx.now_ns - ctx.timer_lateness_ns),
                   config_.ts_s);
      started_ = true;
      tick_start_ns_ = ctx.now_ns;
      publish_tick(ctx.now_ns);
      return true;
    }
    (void)ready();
    if (!have_pending_ || !started_) return false;
    have_pending_ = false;
    const double frac = static_cast<double>(ctx.now_ns - tick_start_ns_) * 1e-9 / config_.ts_s;
    (void)core_.offer_at(pending_, std::min(frac, 1.0));
    return true;
  }
  // Lockstep.
  if (!started_) {
    started_ = true;
    if (done()) {
      exec_.request_stop();
      return false;
    }
    publish_tick(ctx.now_ns);
    return true;
  }
  if (ready()) {
    exec_.end_tick(core_.tick());
    finish_tick();
    if (done()) {
      exec_.request_stop();
      return true;
    }
    publish_tick(node::now_ns());
    return true;
  }
  if (ctx.now_ns - last_publish_ns_ >=
      static_cast<std::uint64_t>(config_.lockstep_announce_s * 1e9))
    publish_tick(ctx.now_ns);  // the gateway may have missed it (start-up)
  return false;
}

int PlantNode::run(const node::StopFlag& stop) {
  using Clock = std::chrono::steady_clock;
  if (config_.mode ==
      ClockMode::kLockstep) {  // a reliable volatile topic: wait until the gateway listens
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(config_.startup_wait_s));
    while (!stop.load() && Clock::now() < until &&
           (encoder_.status().matched() == 0 || actuation_.status().matched() == 0))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    {
      const auto lk = exec_.lock();
      node::StepContext c;
      c.now_ns = node::now_ns();
      (void)step(c);  // publishes tick 0
    }
  }
  (void)exec_.run(stop);
  std::uint64_t csv_waits = 0;
  if (log_ != nullptr) {
    std::fflush(log_);
    if (!log_sink_->flush())
      node::logf("[%s] the CSV log '%s' is not all written yet (the disk is slow)\n",
                 config_.name.c_str(), config_.log_path.c_str());
    csv_waits = log_sink_->stats().waits;
  }
  node::logf(
      "[%s] stopped at tick %llu (stale actuations %llu, expired holds %llu, overruns %llu, "
      "ticks not published %llu, CSV rows that waited for the disk %llu)\n",
      config_.name.c_str(), static_cast<unsigned long long>(core_.tick()),
      static_cast<unsigned long long>(core_.stale()),
      static_cast<unsigned long long>(core_.holds_expired()),
      static_cast<unsigned long long>(exec_.overruns()),
      static_cast<unsigned long long>(skipped_ticks_), static_cast<unsigned long long>(csv_waits));
  return 0;
}

}  // namespace digitus::plant
