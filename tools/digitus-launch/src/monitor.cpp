#include "digitus/launch/monitor.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "digitus/controller/metrics.hpp"
#include "digitus/launch/incidents.hpp"
#include "digitus/node/runtime.hpp"

namespace digitus::launch {

using nlohmann::json;

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.count = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {  // nearest rank: the smallest value with >= q of the samples
    const auto r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size(), std::max<std::size_t>(r, 1)) - 1];
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.max = v.back();
  return p;
}

namespace {
constexpr std::uint64_t kNoTime = 0;

struct TickRow {
  double w = std::nan("");
  std::uint64_t w_age = ~0ULL;  // 0: from the window of this very tick
  double y = std::nan("");
  double u = std::nan("");
  std::uint64_t state_rx = kNoTime, command_rx = kNoTime;
  std::uint64_t state_stamp = 0, command_stamp = 0;  // the writers' CLOCK_MONOTONIC stamps
};

// The time from one message to a later one. Both writers stamp with CLOCK_MONOTONIC (the
// gateway a FingerState when it publishes it, a controller a MotorCommand when its step
// ends); on one host the stamps measure the stack alone. The monitor's own receive times add
// its own scheduling: it runs at SCHED_OTHER and reads the command after every real-time
// node that woke on the state, so at 1 kHz it saw 240 commands per finger a minute a period
// after their state while the gateway took 15 in all as stale (docs/realtime.md). Receive
// times serve only when the stamps are not plausible (another host's clock, a zero stamp).
std::uint64_t delay_ns(std::uint64_t from_stamp, std::uint64_t to_stamp, std::uint64_t from_rx,
                       std::uint64_t to_rx) {
  if (from_stamp != 0 && to_stamp >= from_stamp && to_stamp - from_stamp < 10'000'000'000ULL)
    return to_stamp - from_stamp;
  return to_rx >= from_rx ? to_rx - from_rx : 0;
}

// When a message was written: its writer's stamp when plausible on this host (not after the
// monitor received it, and less than a second before), else the monitor's receive time. The
// monitor reads late (above), so machine stalls are matched to a state by its stamp.
std::uint64_t event_time(std::uint64_t stamp, std::uint64_t rx) {
  return stamp != 0 && stamp <= rx && rx - stamp < 1'000'000'000ULL ? stamp : rx;
}

struct FingerStore {
  std::map<std::uint64_t, TickRow> ticks;
  bus::TrajectoryWindow last_window{};
  bool have_window = false;
  std::uint64_t replan_tick = ~0ULL;  // first tick of the plan made for a pending intent
  // intent_to_motion: the latest position, the position when the pending intent arrived, and
  // the direction of the new plan (+1/-1, 0 while unknown) once a window has departed from
  // the previous plan.
  double last_y = std::nan("");
  std::uint64_t last_y_tick = 0;
  double motion_start = std::nan("");
  bool motion_replanned = false;
  int motion_dir = 0;
  std::uint8_t gw_mode = 0;
  std::uint64_t gw_safe_count = 0;        // GatewayStatus::safe_transitions[f] last seen
  bool ever_active = false;               // the gateway reported it ACTIVE at least once
  std::uint8_t mode_at_last_state = 0;    // the gateway's mode when its last state arrived
  std::vector<std::uint64_t> safe_rx;  // times of transitions into SAFE (status stamps)
  double dt = 0;
};

json pct_json(const Percentiles& p) {
  if (p.count == 0) return {{"p50", nullptr}, {"p99", nullptr}, {"count", 0}};
  return {{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}, {"count", p.count}};
}
}  // namespace

struct Monitor::Store {
  mutable std::mutex mu;
  std::map<std::uint8_t, FingerStore> fingers;
  std::map<std::string, bus::NodeStatus> status;
  bus::GatewayStatus gateway{};
  bool have_gateway = false;
  // state_to_actuation: earliest FingerState{k} (stamp and receive time) per tick.
  std::map<std::uint64_t, std::pair<std::uint64_t, std::uint64_t>> state_time;
  std::map<std::uint64_t, bool> actuated;
  std::vector<double> state_to_actuation_us;
  // intent_to_command
  bool intent_pending = false;
  std::uint64_t intent_rx = 0;
  int last_grasp = -1;
  // GraspIntent samples seen, their seq range, and each change of grasp: the first seq that
  // carried it (a reliable topic across a lossy link: tests/boards compares the boards' lists).
  std::uint64_t intent_samples = 0, intent_first_seq = 0, intent_last_seq = 0;
  std::vector<std::pair<std::uint64_t, int>> grasp_changes;
  std::vector<double> intent_to_command_us;
  // intent_to_motion
  bool motion_pending = false;
  std::uint64_t motion_intent_rx = 0;
  std::vector<double> intent_to_motion_us;
  std::function<std::uint64_t()> clock;
  std::uint64_t samples = 0;
  std::uint64_t last_state_rx = 0;  // any finger
  // hand/touch: samples seen and the largest force estimate per finger (its six sensors).
  std::uint64_t touch_samples = 0;
  std::array<double, bus::kFingerCount> touch_max_n{};
};

struct Monitor::Readers {
  std::vector<std::shared_ptr<void>> all;  // type-erased owners of the typed readers
  std::atomic<bool> frozen{false};         // freeze(): samples are dropped from then on
  template <class T>
  void add(bus::Participant& p, std::function<void(const T&)> f) {
    bus::ReaderOptions<T> o;
    o.qos = bus::listen_qos(bus::TypeOf<T>::kId);  // an observer matches writers of any rate
    o.on_sample = [this, f = std::move(f)](const T& m) {
      if (!frozen.load(std::memory_order_acquire)) f(m);
    };
    all.push_back(std::make_shared<bus::Reader<T>>(p, std::move(o)));
  }
};

Monitor::Monitor(bus::Participant& participant, MonitorOptions options)
    : options_(options), store_(std::make_unique<Store>()), readers_(std::make_unique<Readers>()) {
  Store& s = *store_;
  s.clock = options_.clock ? options_.clock : [] { return node::now_ns(); };
  auto& r = *readers_;
  r.add<bus::NodeStatus>(participant, [&s](const bus::NodeStatus& m) {
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    s.status[std::string(m.node.view())] = m;
  });
  r.add<bus::GatewayStatus>(participant, [&s](const bus::GatewayStatus& m) {
    const std::uint64_t rx = s.clock();
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    s.gateway = m;
    s.have_gateway = true;
    // The gateway's exact count, not its sampled modes: at 1 kHz a SAFE episode can end
    // between two status samples. Times by the gateway's stamp when plausible (it publishes
    // at once on a mode change), else the receive time.
    const std::uint64_t t = event_time(m.stamp_ns, rx);
    for (std::uint8_t f = 0; f < bus::kFingerCount; ++f) {
      FingerStore& fs = s.fingers[f];
      // A smaller count is a restarted gateway: all of its transitions are new.
      const std::uint64_t n = m.safe_transitions[f];
      const std::uint64_t added = n >= fs.gw_safe_count ? n - fs.gw_safe_count : n;
      fs.gw_safe_count = n;
      // Transitions of a finger never ACTIVE are OFF -> SAFE at start-up (no controller
      // yet), not faults.
      if (fs.ever_active || m.mode[f] == 1)
        for (std::uint64_t i = 0; i < added; ++i) fs.safe_rx.push_back(t);
      fs.gw_mode = m.mode[f];
      fs.ever_active = fs.ever_active || m.mode[f] == 1;
    }
  });
  r.add<bus::HandTouch>(participant, [&s](const bus::HandTouch& m) {
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    ++s.touch_samples;
    for (std::size_t i = 0; i < bus::HandTouch::kSensors; ++i) {
      const std::uint8_t f = bus::HandTouch::kGroupFinger[i / bus::HandTouch::kSensorsPerFinger];
      s.touch_max_n[f] = std::max(s.touch_max_n[f], m.force_n[i]);
    }
  });
  const double thr = options_.motion_threshold_deg;
  r.add<bus::FingerState>(participant, [&s, thr](const bus::FingerState& m) {
    const std::uint64_t rx = s.clock();
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    TickRow& row = s.fingers[m.finger].ticks[m.tick];
    row.y = m.position_deg;
    if (row.state_rx == kNoTime) {
      row.state_rx = rx;
      row.state_stamp = m.stamp_ns;
    }
    s.last_state_rx = std::max(s.last_state_rx, rx);
    auto [it, fresh] = s.state_time.emplace(m.tick, std::make_pair(m.stamp_ns, rx));
    if (!fresh) it->second = std::min(it->second, std::make_pair(m.stamp_ns, rx));
    FingerStore& fs = s.fingers[m.finger];
    fs.mode_at_last_state = fs.gw_mode;
    if (std::isnan(fs.last_y) || m.tick >= fs.last_y_tick) {
      fs.last_y = m.position_deg;
      fs.last_y_tick = m.tick;
    }
    // rx < intent: read before the intent's callback took the lock, so older than it.
    if (!s.motion_pending || rx < s.motion_intent_rx) return;
    // A finger without a state before the intent starts from its first state after it.
    if (std::isnan(fs.motion_start)) fs.motion_start = m.position_deg;
    const double moved = m.position_deg - fs.motion_start;
    // Towards the new plan when the windows tell it; any direction for a finger the monitor
    // has seen no window of. 1e-9: positions are whole counts times 1.44 deg, in floating point.
    const bool hit = fs.have_window ? fs.motion_dir != 0 && moved * fs.motion_dir >= thr - 1e-9
                                    : std::abs(moved) >= thr - 1e-9;
    if (hit) {
      s.intent_to_motion_us.push_back(static_cast<double>(rx - s.motion_intent_rx) * 1e-3);
      s.motion_pending = false;
    }
  });
  const double tol = options_.replan_tolerance_deg;
  r.add<bus::TrajectoryWindow>(participant, [&s, tol](const bus::TrajectoryWindow& m) {
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    FingerStore& fs = s.fingers[m.finger];
    const std::size_t n = std::min<std::size_t>(m.setpoints_deg.size, bus::kMaxWindow);
    for (std::size_t i = 0; i < n; ++i) {  // the window of tick k says w(k+i); age i
      TickRow& row = fs.ticks[m.tick + i];
      if (i <= row.w_age) {
        row.w = m.setpoints_deg[i];
        row.w_age = i;
      }
    }
    if (m.dt > 0) fs.dt = m.dt;
    bool departs = false;  // from the previous plan, over the overlap
    if ((s.intent_pending || s.motion_pending) && fs.have_window && m.tick >= fs.last_window.tick) {
      const std::uint64_t shift = m.tick - fs.last_window.tick;
      const std::size_t prev_n =
          std::min<std::size_t>(fs.last_window.setpoints_deg.size, bus::kMaxWindow);
      for (std::size_t i = 0; i + shift < prev_n && i < n; ++i) {
        if (std::abs(m.setpoints_deg[i] - fs.last_window.setpoints_deg[i + shift]) > tol) {
          departs = true;
          break;
        }
      }
    }
    if (s.intent_pending && departs && fs.replan_tick == ~0ULL) fs.replan_tick = m.tick;
    if (s.motion_pending) {
      if (departs) fs.motion_replanned = true;
      // The direction of the new plan: its farthest set point against the start position
      // (updated by every later window: a delayed finger's plan starts moving later).
      if (fs.motion_replanned && n > 0 && !std::isnan(fs.motion_start)) {
        const double d = m.setpoints_deg[n - 1] - fs.motion_start;
        if (std::abs(d) > tol) fs.motion_dir = d > 0 ? 1 : -1;
      }
    }
    fs.last_window = m;
    fs.have_window = true;
  });
  r.add<bus::MotorCommand>(participant, [&s](const bus::MotorCommand& m) {
    const std::uint64_t rx = s.clock();
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    FingerStore& fs = s.fingers[m.finger];
    TickRow& row = fs.ticks[m.tick];
    if (row.command_rx == kNoTime) {
      row.command_rx = rx;
      row.command_stamp = m.stamp_ns;
    }
    if (s.intent_pending && fs.replan_tick != ~0ULL && m.tick >= fs.replan_tick) {
      s.intent_to_command_us.push_back(static_cast<double>(rx - s.intent_rx) * 1e-3);
      s.intent_pending = false;
      for (auto& [f, other] : s.fingers) other.replan_tick = ~0ULL;
    }
  });
  r.add<bus::Actuation>(participant, [&s](const bus::Actuation& m) {
    const std::uint64_t rx = s.clock();
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    for (std::uint8_t f = 0; f < bus::kFingerCount; ++f) {
      auto it = s.fingers.find(f);
      if (it == s.fingers.end()) continue;  // a finger nobody has reported on
      TickRow& row = it->second.ticks[m.tick];
      if (std::isnan(row.u)) row.u = m.duty_pct[f];
    }
    if (!s.actuated.emplace(m.tick, true).second) return;  // first Actuation of the tick only
    auto st = s.state_time.find(m.tick);
    if (st == s.state_time.end()) return;
    const auto [stamp, state_rx] = st->second;
    // The gateway stamps both messages: stamps when plausible, else receive times.
    s.state_to_actuation_us.push_back(
        static_cast<double>(delay_ns(stamp, m.stamp_ns, state_rx, rx)) * 1e-3);
  });
  r.add<bus::GraspIntent>(participant, [&s](const bus::GraspIntent& m) {
    const std::uint64_t rx = s.clock();
    std::lock_guard<std::mutex> lk(s.mu);
    ++s.samples;
    if (s.intent_samples++ == 0) s.intent_first_seq = m.seq;
    s.intent_last_seq = m.seq;
    if (static_cast<int>(m.grasp_id) == s.last_grasp) return;  // not a new intent
    s.last_grasp = m.grasp_id;
    if (s.grasp_changes.size() < 10000) s.grasp_changes.emplace_back(m.seq, m.grasp_id);
    s.intent_pending = true;
    s.intent_rx = rx;
    // intent_to_motion: a pending intent that no finger acted on yet is superseded.
    s.motion_pending = true;
    s.motion_intent_rx = rx;
    for (auto& [f, fs] : s.fingers) {
      fs.replan_tick = ~0ULL;
      fs.motion_start = fs.last_y;
      fs.motion_replanned = false;
      fs.motion_dir = 0;
    }
  });
}

Monitor::~Monitor() {
  readers_.reset();  // no callback after this
}

void Monitor::freeze() { readers_->frozen.store(true, std::memory_order_release); }

std::uint64_t Monitor::samples() const {
  std::lock_guard<std::mutex> lk(store_->mu);
  return store_->samples;
}

json Monitor::report(const std::vector<NodeReport>& nodes,
                     const std::map<std::string, FingerTrace>* plant,
                     const std::vector<Stall>* stalls) const {
  std::lock_guard<std::mutex> lk(store_->mu);
  const Store& s = *store_;
  json fingers = json::object();
  for (const auto& [id, fs] : s.fingers) {
    const std::string name(bus::finger_name(id));
    std::vector<double> w, y, u;
    std::uint64_t misses = 0, states = 0, misses_in_stalls = 0;
    json miss_ticks = json::array();  // the first misses: tick, and why, to find them in the logs
    std::size_t listed_in_stalls = 0, listed_outside = 0;
    const double ts = fs.dt > 0 ? fs.dt : options_.ts;
    const auto ts_ns = static_cast<std::uint64_t>(ts * 1e9);
    // Misses count between the first and the last command of the finger: states before its
    // controller started or after it stopped are start-up and shutdown, not misses.
    std::uint64_t first_cmd = ~0ULL, last_cmd = 0;
    for (const auto& [k, row] : fs.ticks) {
      if (row.command_rx != kNoTime) {
        first_cmd = std::min(first_cmd, k);
        last_cmd = std::max(last_cmd, k);
      }
    }
    // The first kStartupTicks ticks from the first command are the loop's start-up: the
    // participants are still matching (a controller's first states can come later than the
    // monitor's); misses there are counted apart (deadline_misses_at_start).
    std::uint64_t misses_at_start = 0;
    for (const auto& [k, row] : fs.ticks) {
      if (!std::isnan(row.y)) ++states;
      // A command that never came, or came a sample period or more after the state (by the
      // writers' stamps when plausible: delay_ns).
      const bool commanded = row.command_rx != kNoTime;
      const double after_state_ns =
          commanded ? static_cast<double>(delay_ns(row.state_stamp, row.command_stamp,
                                                   row.state_rx, row.command_rx))
                    : 0.0;
      if (!std::isnan(row.y) && k >= first_cmd && k <= last_cmd &&
          (!commanded || after_state_ns >= ts * 1e9)) {
        if (k < first_cmd + kStartupTicks) {
          ++misses_at_start;
          continue;
        }
        ++misses;
        // Explained by a machine stall (miss_in_stall); the state's time is the gateway's stamp.
        const std::uint64_t state_t = event_time(row.state_stamp, row.state_rx);
        const bool in_stall = stalls != nullptr && miss_in_stall(*stalls, state_t, ts_ns);
        if (in_stall) ++misses_in_stalls;
        // The first 20 of each kind, in tick order.
        if ((in_stall ? listed_in_stalls : listed_outside)++ < 20)
          miss_ticks.push_back(
              {{"tick", k},
               {"command_after_state_ms", commanded ? json(after_state_ns * 1e-6) : json()},
               {"in_stall", in_stall}});
      }
      if (!std::isnan(row.w) && !std::isnan(row.y) && !std::isnan(row.u)) {
        w.push_back(row.w);
        y.push_back(row.y);
        u.push_back(row.u);
      }
    }
    if (states == 0 && fs.safe_rx.empty()) continue;  // only gateway modes seen
    // SAFE after the last FingerState is the gateway's answer to the plant stopping at the
    // end of the run, not a fault during it: counted apart.
    // SAFE within the start-up (kStartupTicks after the first command arrived) is counted
    // apart too, like the misses there.
    const auto first_cmd_it = fs.ticks.find(first_cmd);
    const std::uint64_t startup_end =
        first_cmd_it == fs.ticks.end() || first_cmd_it->second.command_rx == kNoTime
            ? 0
            : first_cmd_it->second.command_rx + kStartupTicks * ts_ns;
    const auto at_start = static_cast<std::uint64_t>(
        std::count_if(fs.safe_rx.begin(), fs.safe_rx.end(),
                      [&](std::uint64_t t) { return t <= startup_end; }));
    const auto during = static_cast<std::uint64_t>(
        std::count_if(fs.safe_rx.begin(), fs.safe_rx.end(), [&](std::uint64_t t) {
          return t > startup_end && t <= s.last_state_rx;
        }));
    json f;
    f["samples"] = w.size();
    f["states"] = states;
    f["deadline_misses"] = misses;
    f["safe_transitions"] = during;
    f["safe_transitions_at_end"] = fs.safe_rx.size() - during - at_start;
    f["safe_transitions_at_start"] = at_start;
    f["deadline_misses_in_stalls"] = misses_in_stalls;
    f["deadline_misses_at_start"] = misses_at_start;
    f["deadline_miss_ticks"] = miss_ticks;
    // SAFE transitions a machine stall explains (safe_in_stall).
    std::uint64_t safe_in_stalls = 0;
    if (stalls != nullptr)
      for (std::uint64_t t : fs.safe_rx)
        if (t > startup_end && t <= s.last_state_rx && safe_in_stall(*stalls, t, ts_ns))
          ++safe_in_stalls;
    f["safe_transitions_in_stalls"] = safe_in_stalls;
    // The last GatewayStatus's own figures: `safe_episodes` is its whole count (start-up and
    // end included, the last gateway instance only); the transitions above are its
    // increments over the run, with times for the stall attribution.
    static const char* const kModes[] = {"off", "active", "safe"};
    f["mode_at_end"] = fs.mode_at_last_state < 3 ? kModes[fs.mode_at_last_state] : "?";
    f["ever_active"] = fs.ever_active;
    if (s.have_gateway) {
      f["safe_episodes"] = s.gateway.safe_transitions[id];
      f["rejected_commands"] = s.gateway.rejected[id];
    } else {
      f["safe_episodes"] = f["rejected_commands"] = nullptr;
    }
    f["source"] = "bus";
    if (!w.empty()) {
      const controller::RunMetrics m = controller::compute_metrics(w, y, u, ts, 0.0);
      f["iae"] = m.iae;
      f["rmse"] = m.rmse;
      f["max_abs_error"] = m.max_abs_error;
    } else {
      f["iae"] = f["rmse"] = f["max_abs_error"] = nullptr;
    }
    f["energy_j"] = nullptr;
    // Touch sensors (hand/touch), when the topic had data; the thumb rotator has none.
    if (s.touch_samples > 0 && id != static_cast<std::uint8_t>(bus::Finger::kThumbAbduction)) {
      f["touch_samples"] = s.touch_samples;
      f["touch_max_force_n"] = s.touch_max_n[id];
    }
    fingers[name] = f;
  }
  if (plant) {  // energy from the plant log; tracking too where the bus saw nothing
    for (const auto& [name, tr] : *plant) {
      json& f = fingers[name];
      if (!tr.energy.empty() && !std::isnan(tr.energy.back())) f["energy_j"] = tr.energy.back();
      if (!f.contains("iae") || f["iae"].is_null()) {
        std::vector<double> w, y, u;
        for (std::size_t i = 0; i < tr.t.size(); ++i) {
          if (std::isnan(tr.setpoint[i])) continue;
          w.push_back(tr.setpoint[i]);
          y.push_back(tr.position[i]);
          u.push_back(tr.duty[i]);
        }
        const double ts = tr.t.size() > 1 ? tr.t[1] - tr.t[0] : options_.ts;
        if (!w.empty()) {
          const controller::RunMetrics m = controller::compute_metrics(w, y, u, ts, 0.0);
          f["iae"] = m.iae;
          f["rmse"] = m.rmse;
          f["max_abs_error"] = m.max_abs_error;
          f["samples"] = w.size();
          f["source"] = "plant_csv";
        }
      }
      for (const char* k :
           {"iae", "rmse", "max_abs_error", "deadline_misses", "safe_transitions"}) {
        if (!f.contains(k)) f[k] = nullptr;
      }
    }
  }
  json jnodes = json::object();
  auto status_json = [](const bus::NodeStatus& st, json& j) {
    j["step_us"] = {{"p50", st.step_median_us}, {"p99", st.step_p99_us}, {"max", st.step_max_us}};
    j["deadline_misses"] = st.deadline_misses;
    j["mode"] = st.mode;
    j["text"] = std::string(st.text.view());
  };
  std::map<std::string, bool> covered;
  for (const auto& n : nodes) {
    json j;
    j["restarts"] = n.restarts;
    j["starts"] = n.starts;
    j["failed"] = n.failed;
    j["cpu_s"] = n.cpu_s;  // the node's own process (wait4); children it reaped included
    j["cpu_pct"] = n.alive_s > 0 ? 100.0 * n.cpu_s / n.alive_s : 0.0;  // of one core
    if (n.last_signal)
      j["last_signal"] = n.last_signal;
    else
      j["last_exit_code"] = n.last_exit_code;
    if (!n.note.empty()) j["note"] = n.note;
    auto it = s.status.find(n.status_name);
    if (!n.status_name.empty() && n.status_name.back() == '*') {  // prefix match
      const std::string prefix = n.status_name.substr(0, n.status_name.size() - 1);
      it = std::find_if(s.status.begin(), s.status.end(), [&](const auto& kv) {
        return kv.first.rfind(prefix, 0) == 0 && !covered.count(kv.first);
      });
    }
    if (it != s.status.end()) {
      status_json(it->second, j);
      covered[it->first] = true;
    } else {
      j["step_us"] = {{"p50", nullptr}, {"p99", nullptr}};
    }
    jnodes[n.name] = j;
  }
  for (const auto& [name, st] : s.status) {  // nodes the launcher did not start
    if (covered.count(name)) continue;
    json j;
    status_json(st, j);
    j["restarts"] = nullptr;
    jnodes[name] = j;
  }
  json rep;
  rep["fingers"] = fingers;
  rep["nodes"] = jnodes;
  rep["latency_us"] = {{"intent_to_command", pct_json(percentiles(s.intent_to_command_us))},
                       {"intent_to_motion", pct_json(percentiles(s.intent_to_motion_us))},
                       {"state_to_actuation", pct_json(percentiles(s.state_to_actuation_us))}};
  json changes = json::array();
  for (const auto& [seq, grasp] : s.grasp_changes) changes.push_back({seq, grasp});
  rep["intents"] = {{"samples", s.intent_samples},
                    {"first_seq", s.intent_first_seq},
                    {"last_seq", s.intent_last_seq},
                    {"changes", changes}};
  if (s.have_gateway) {
    rep["gateway"] = {{"stale_commands", s.gateway.stale_commands},
                      {"invalid_commands", s.gateway.invalid_commands},
                      {"deadline_misses", s.gateway.deadline_misses},
                      {"liveliness_losses", s.gateway.liveliness_losses},
                      {"clamped_commands", s.gateway.clamped_commands}};
    json by = json::object();
    for (std::size_t v = 0; v < bus::kGatewayVerdicts; ++v)
      by[bus::kGatewayVerdictNames[v]] = s.gateway.verdicts[v];
    rep["gateway"]["verdicts"] = by;
  }
  return rep;
}

std::vector<std::string> critical_failures(const json& report,
                                           const std::vector<std::string>& critical) {
  std::vector<std::string> out;
  const json& fingers = report.at("fingers");
  auto check = [&](const std::string& name) {
    if (!fingers.contains(name)) {
      out.push_back(name + ": no state of it was seen on the bus");
      return;
    }
    const json& f = fingers.at(name);
    if (!f.value("ever_active", false)) {
      out.push_back(name + ": never became ACTIVE");
    } else if (f.value("mode_at_end", std::string()) == "safe") {
      out.push_back(name + ": ended SAFE");
    }
  };
  if (critical.empty()) {  // every finger the run controlled
    for (const auto& [name, f] : fingers.items())
      if (f.value("states", 0) > 0) check(name);
  } else {
    for (const auto& name : critical) check(name);
  }
  return out;
}

namespace {
std::string num(const json& v, const char* fmt = "%.3f") {
  if (v.is_null()) return "-";
  char b[64];
  if (v.is_number_float())
    std::snprintf(b, sizeof b, fmt, v.get<double>());
  else if (v.is_number())
    std::snprintf(b, sizeof b, "%lld", static_cast<long long>(v.get<double>()));
  else
    return v.dump();
  return b;
}
std::string field(const json& o, const char* k) { return o.contains(k) ? num(o[k]) : "-"; }
}  // namespace

std::string format_table(const json& r) {
  std::ostringstream out;
  char line[256];
  out << "fingers\n";
  // misses / safe: all of them, and (after the slash) those a machine stall explains.
  std::snprintf(line, sizeof line, "  %-16s %10s %10s %10s %10s %10s %8s %8s %8s\n", "finger",
                "iae", "rmse", "max_err", "energy_j", "misses/st", "safe/st", "end", "rejected");
  out << line;
  for (const auto& [name, f] : r.at("fingers").items()) {
    const std::string m = field(f, "deadline_misses") + "/" + field(f, "deadline_misses_in_stalls");
    const std::string sf =
        field(f, "safe_transitions") + "/" + field(f, "safe_transitions_in_stalls");
    std::snprintf(line, sizeof line, "  %-16s %10s %10s %10s %10s %10s %8s %8s %8s\n",
                  name.c_str(), field(f, "iae").c_str(), field(f, "rmse").c_str(),
                  field(f, "max_abs_error").c_str(), field(f, "energy_j").c_str(), m.c_str(),
                  sf.c_str(), f.value("mode_at_end", std::string("-")).c_str(),
                  field(f, "rejected_commands").c_str());
    out << line;
  }
  if (r.contains("gateway") && r["gateway"].contains("verdicts")) {
    std::string v;
    for (const auto& [k, n] : r["gateway"]["verdicts"].items())
      if (k != "accepted" && n.get<std::uint64_t>() > 0) v += " " + k + " " + num(n);
    out << "gateway rejections:" << (v.empty() ? " none" : v) << "\n";
  }
  if (r.contains("machine") && r["machine"].is_object()) {
    const json& mc = r["machine"];
    const std::string preemption = mc.value("kernel_preemption", std::string());
    std::snprintf(line, sizeof line,
                  "machine stalls (a CPU not running for > %s ms): %s, max %s ms, total %s ms%s; "
                  "kernel preemption %s\n",
                  field(mc, "threshold_ms").c_str(), field(mc, "count").c_str(),
                  field(mc, "max_ms").c_str(), field(mc, "total_ms").c_str(),
                  mc.value("conclusive", false) ? "" : " (watch not at SCHED_FIFO 99: a hint)",
                  preemption.empty() ? "unknown" : preemption.c_str());
    out << line;
  }
  out << "nodes\n";
  std::snprintf(line, sizeof line, "  %-20s %12s %12s %9s %8s\n", "node", "step_p50_us",
                "step_p99_us", "restarts", "cpu_%");
  out << line;
  for (const auto& [name, n] : r.at("nodes").items()) {
    const json su = n.value("step_us", json::object());
    std::snprintf(line, sizeof line, "  %-20s %12s %12s %9s %8s\n", name.c_str(),
                  field(su, "p50").c_str(), field(su, "p99").c_str(), field(n, "restarts").c_str(),
                  field(n, "cpu_pct").c_str());
    out << line;
  }
  out << "latency_us\n";
  for (const auto& [name, l] : r.at("latency_us").items()) {
    std::snprintf(line, sizeof line, "  %-20s p50 %10s  p99 %10s  (n=%s)\n", name.c_str(),
                  field(l, "p50").c_str(), field(l, "p99").c_str(), field(l, "count").c_str());
    out << line;
  }
  out << format_incidents(r);  // nothing without incidents
  return out.str();
}

}  // namespace digitus::launch
