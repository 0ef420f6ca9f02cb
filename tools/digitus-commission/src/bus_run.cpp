#include "digitus/commission/bus_run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>

#include "digitus/common/error.hpp"
#include "digitus/common/fingers.hpp"

namespace digitus::commission {

namespace {
using Clock = std::chrono::steady_clock;
constexpr std::uint8_t kModeActive = 1, kModeSafe = 2;

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
          .count());
}

struct Channel {
  std::size_t finger = 0;
  std::unique_ptr<FingerExperiment> exp;
  bool have_tick = false;
  std::uint64_t last_tick = 0;
  std::uint32_t epoch = 0;
  std::uint64_t seq = 0;
  double last_duty = 0.0;  // commanded for last_tick
  bool recording = false;
  bool saw_inactive = false;            // the gateway showed it not ACTIVE since we joined
  std::uint64_t safe_count = 0;         // GatewayStatus.safe_transitions when recording started
  bool have_status = false;             // a GatewayStatus was seen
  bool active = false;                  // ACTIVE (and admissible) in the last status
  std::uint64_t active_since_tick = 0;  // the newest tick when it was seen ACTIVE
  std::uint64_t safe_at_join = 0;       // its safe_transitions then
  int retries = 0;                      // recordings restarted after a SAFE transition
  Clock::time_point first_command{}, last_state{};
};
}  // namespace

PostureRun run_posture(bus::Participant& p, const std::vector<std::size_t>& fingers,
                       const ExperimentOptions& opt, const std::string& posture,
                       const BusRunOptions& ro, const std::atomic<bool>& stop) {
  const std::vector<double> excitation = opt.excitation();
  std::vector<Channel> ch(fingers.size());
  std::array<int, kFingerCount> slot{};
  slot.fill(-1);
  for (std::size_t i = 0; i < fingers.size(); ++i) {
    ch[i].finger = fingers[i];
    ch[i].exp = std::make_unique<FingerExperiment>(excitation, opt);
    slot[fingers[i]] = static_cast<int>(i);
  }

  bus::Trigger trigger;
  std::mutex m;
  bool estop = false;
  std::string estop_text;
  bus::GatewayStatus gw{};
  bool have_gw = false;

  bus::Writer<bus::MotorCommand> out(p);
  bus::ReaderOptions<bus::FingerState> so;
  so.queue_depth = 256;
  so.trigger = &trigger;
  bus::Reader<bus::FingerState> states(p, so);
  bus::ReaderOptions<bus::GatewayStatus> go;
  go.qos = bus::listen_qos(bus::TypeId::kGatewayStatus);
  go.trigger = &trigger;
  go.on_sample = [&](const bus::GatewayStatus& s) {
    std::lock_guard<std::mutex> lock(m);
    gw = s;
    have_gw = true;
  };
  bus::Reader<bus::GatewayStatus> gateway(p, go);
  bus::ReaderOptions<bus::EmergencyStop> eo;
  eo.trigger = &trigger;
  eo.on_sample = [&](const bus::EmergencyStop& e) {
    std::lock_guard<std::mutex> lock(m);
    if (e.engaged && !estop) {
      estop = true;
      estop_text =
          "e-stop engaged by " + std::string(e.source.view()) + ": " + std::string(e.reason.view());
    }
  };
  bus::Reader<bus::EmergencyStop> estop_reader(p, eo);

  PostureRun run;
  const auto send = [&](Channel& c, std::uint64_t tick, double duty) {
    bus::MotorCommand cmd;
    cmd.finger = static_cast<std::uint8_t>(c.finger);
    cmd.stamp_ns = now_ns();
    cmd.seq = ++c.seq;
    cmd.tick = tick;
    cmd.duty_pct = duty;
    cmd.controller_id = ro.controller_id;
    (void)out.write(cmd);
  };
  const auto stop_with = [&](const std::string& why) {
    run.aborted = true;
    run.abort_reason = why;
    for (auto& c : ch) {  // duty 0 for the newest tick and the next (whichever the plant takes)
      if (!c.have_tick) continue;
      send(c, c.last_tick, 0.0);
      send(c, c.last_tick + 1, 0.0);
      run.zero_commands += 2;
    }
  };

  const Clock::time_point start = Clock::now();
  for (auto& c : ch) c.last_state = start;
  Clock::time_point loop_at = start;
  const auto all_done = [&] {
    for (const auto& c : ch)
      if (!c.exp->done()) return false;
    return true;
  };
  while (!stop.load() && !all_done()) {
    // Sleep until any reader delivered something new (or 50 ms: the timeouts below).
    const std::uint64_t seen = states.received() + gateway.received() + estop_reader.received();
    (void)trigger.wait_until(Clock::now() + std::chrono::milliseconds(50), [&] {
      return states.received() + gateway.received() + estop_reader.received() != seen;
    });
    // Time this process did not run (stopped, or the machine stalled) is not time the hand
    // was silent: after such a gap (the loop wakes at least every 50 ms) the state watchdog
    // runs from now, and the readers get their round to deliver what came meanwhile (in
    // lockstep a stopped commissioner is SAFE only after the gateway's 2 s lockstep deadline,
    // and its own lost_state_s would otherwise fire first on waking). The watchdogs below
    // judge at this one instant: a stop later in this round is the next round's gap.
    const Clock::time_point now = Clock::now();
    if (std::chrono::duration<double>(now - loop_at).count() > ro.lost_state_s / 4)
      for (auto& c : ch) c.last_state = now;  // (no state can be newer than the wake-up)
    loop_at = now;
    // Safety first: e-stop and gateway modes.
    bus::GatewayStatus g{};
    bool hg = false;
    {
      std::lock_guard<std::mutex> lock(m);
      if (estop) {
        stop_with(estop_text);
        break;
      }
      g = gw;
      hg = have_gw;
    }
    if (hg) {
      for (auto& c : ch) {
        const std::uint8_t mode = g.mode[c.finger];
        if (!c.have_status) {
          c.have_status = true;
          c.safe_at_join = g.safe_transitions[c.finger];
        }
        // Not ACTIVE now, or SAFE since we joined (a hand-over through SAFE and recovery can
        // be shorter than the status period): the previous owner has let go.
        if (mode != kModeActive || g.safe_transitions[c.finger] > c.safe_at_join)
          c.saw_inactive = true;
        if (c.recording && (mode == kModeSafe || g.safe_transitions[c.finger] > c.safe_count)) {
          const std::string why =
              "gateway put " + std::string(finger_name(c.finger)) + " SAFE during the experiment";
          if (c.retries >= ro.safe_retries) {
            stop_with(why);
            break;
          }
          // Record the posture again from the start: duty 0 (below) until the gateway has the
          // finger ACTIVE under our commands again, the settling time, then a new excitation.
          ++c.retries;
          run.retries.emplace_back(
              c.finger, why + " after " + std::to_string(c.exp->recorded()) +
                            " samples: recording again (retry " + std::to_string(c.retries) +
                            " of " + std::to_string(ro.safe_retries) + ")");
          if (ro.on_retry) ro.on_retry(c.finger, run.retries.back().second);
          c.exp = std::make_unique<FingerExperiment>(excitation, opt);
          c.recording = false;
          c.active = false;
          c.safe_count = g.safe_transitions[c.finger];
          continue;
        }
        // Recording starts once the gateway shows the finger ACTIVE under our commands (after
        // it was seen not ACTIVE when someone else may have owned it).
        const bool ours =
            c.seq > 0 && mode == kModeActive && (!ro.expect_takeover || c.saw_inactive);
        if (!c.recording && ours && (!c.active || g.safe_transitions[c.finger] != c.safe_count)) {
          c.active = true;  // (re)start the settling time
          c.active_since_tick = c.last_tick;
          c.safe_count = g.safe_transitions[c.finger];
        }
        if (!ours) c.active = false;
        if (!c.recording && c.active &&
            static_cast<double>(c.last_tick - c.active_since_tick) * opt.ts >= ro.settle_s)
          c.recording = true;
      }
      if (run.aborted) break;
    }
    bus::FingerState s;
    while (states.take(s)) {
      if (s.finger >= kFingerCount || slot[s.finger] < 0) continue;
      Channel& c = ch[static_cast<std::size_t>(slot[s.finger])];
      if (c.have_tick && s.epoch != c.epoch) {
        if (c.recording) {
          stop_with("the plant restarted (new epoch) during the experiment of " +
                    std::string(finger_name(c.finger)));
          break;
        }
        c.have_tick = false;  // before recording: follow the new session
      }
      if (c.have_tick && s.tick < c.last_tick) continue;  // old
      if (c.have_tick && s.tick == c.last_tick) {
        // Repeated tick: the gateway re-publishes a state whose command it has not got (a
        // lockstep plant re-announcing; the command topic is best effort): send it again.
        if (!(c.recording && c.exp->done())) send(c, s.tick, c.last_duty);
        continue;
      }
      const bool next = c.have_tick && s.tick == c.last_tick + 1;
      const std::uint64_t missed = c.have_tick && !next ? s.tick - c.last_tick - 1 : 0;
      c.have_tick = true;
      c.epoch = s.epoch;
      c.last_tick = s.tick;
      c.last_state = Clock::now();
      double duty = 0.0;
      if (c.recording && !c.exp->done()) {
        if (c.exp->recorded() > 0) {
          if (next) c.exp->set_applied(s.applied_duty_pct);
          for (std::uint64_t j = 0; j < missed && !c.exp->done(); ++j) c.exp->on_missed_tick();
        }
        if (!c.exp->done()) duty = c.exp->on_state(s.position_deg);
      }
      if (c.exp->done() && c.recording) continue;  // finished: stand aside
      if (c.seq == 0) c.first_command = Clock::now();
      c.last_duty = duty;
      send(c, s.tick, duty);  // duty 0 while taking over
    }
    if (run.aborted) break;
    for (auto& c : ch) {
      const double since = std::chrono::duration<double>(now - c.last_state).count();
      if (!c.have_tick && since > ro.state_timeout_s)
        throw RunTimeError("no FingerState of " + std::string(finger_name(c.finger)) + " within " +
                           std::to_string(ro.state_timeout_s) +
                           " s: is a gateway running with that finger on this domain?");
      if (c.recording && !c.exp->done() && since > ro.lost_state_s) {
        stop_with("lost the FingerState of " + std::string(finger_name(c.finger)) + " for " +
                  std::to_string(since) + " s");
        break;
      }
      if (!c.recording && c.seq > 0 &&
          std::chrono::duration<double>(now - c.first_command).count() > ro.takeover_timeout_s) {
        stop_with("the gateway did not make " + std::string(finger_name(c.finger)) +
                  " ACTIVE under the commissioner's commands within " +
                  std::to_string(ro.takeover_timeout_s) + " s (another controller still owns it?)");
        break;
      }
    }
    if (run.aborted) break;
  }
  for (auto& c : ch) {
    run.logs[c.finger] =
        c.exp->dataset("commissioned " + std::string(finger_name(c.finger)) + ", " + posture);
    run.gaps[c.finger] = c.exp->gaps();
  }
  return run;
}

}  // namespace digitus::commission
