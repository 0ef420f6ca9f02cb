// digitus-test-hand: a test stand-in for digitus-gateway + digitus-plant (written in parallel),
// for the multi-process tests of digitus-finger and digitus-trajectory. In lockstep it plays
// the simulated fingers of plant_sim (one plant_sim::Finger per active finger): per tick k it
// publishes SimClock{k} and FingerState{k} (position = the encoder angle), waits for
// MotorCommand{k} of every active finger (Trigger, no polling), holds each duty over
// [k, k+1), logs t,finger,setpoint,position,duty,current,energy, and checks at the end:
//   --expect finger=deg   final position within --tolerance of deg (from the grasp library)
//   --max-rmse deg        per-finger RMSE of setpoint - position stays below
// Exit 0: all checks pass; 1: a check failed; 2: setup error.
#include <signal.h>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "digitus/common/error.hpp"
#include "digitus/controller/carima.hpp"
#include "digitus/controller/finger_controller.hpp"
#include "digitus/node/runtime.hpp"
#include "digitus/plant_sim/finger.hpp"
#include "digitus/plant_sim/params.hpp"

using namespace digitus;
using Clock = bus::Trigger::Clock;

namespace {
struct Options {
  std::string fingers = "index", csv, write_model, expects;
  int ticks = 300;
  std::string model;  ///< --equivalence MODEL.json: recompute every duty in-process
  double tick_timeout_s = 1.0, start_timeout_s = 20.0, tolerance = 3.0;
  double max_rmse = 0;  ///< > 0: per-finger RMSE of w - y must stay below
  int max_missing = 3;
  bool wall = false;      ///< real time: tick every Ts, commands for k (or k-1) by 0.8 Ts
  int kill_pid = 0;       ///< SIGKILL this process at kill_at_s (the trajectory node) ...
  double kill_at_s = -1;  ///< ... and check that every finger then holds without a spike
  double hold_tol = 2.0;  ///< deg: allowed drift after the kill (from kill + 0.1 s to the end) ///<
                          ///< commands that may be missing (start-up) before the test fails
};

std::vector<std::uint8_t> parse_list(const std::string& s) {
  std::vector<std::uint8_t> out;
  std::stringstream ss(s);
  std::string n;
  while (std::getline(ss, n, ',')) {
    bool ok = false;
    for (std::uint8_t f = 0; f < bus::kFingerCount; ++f)
      if (bus::finger_name(f) == n) {
        out.push_back(f);
        ok = true;
      }
    if (!ok) throw ConfigError("unknown finger '" + n + "'");
  }
  return out;
}

int run(const node::NodeContext& ctx, const Options& o) {
  const auto hp = plant_sim::default_hand_params();
  const auto fingers = parse_list(o.fingers);
  if (!o.write_model.empty()) {  // the model the test designs the controllers on
    const plant_sim::Finger f(hp.fingers[1]);
    const auto la = f.linear_approx();
    controller::save_model(
        controller::zoh_integrator_lag(la.gain_deg_per_s_per_pct, la.tau_s, 0.01), o.write_model);
    return 0;
  }
  const double ts = 0.01;
  std::vector<plant_sim::Finger> plant;
  for (auto f : fingers) plant.emplace_back(hp.fingers[f]);

  bus::Participant p(ctx.bus);
  bus::Trigger wake;
  std::array<bus::LatestValue<bus::MotorCommand>, bus::kFingerCount> cmd_in;
  std::array<bus::LatestValue<bus::TrajectoryWindow>, bus::kFingerCount> win_in;
  bus::ReaderOptions<bus::MotorCommand> co;
  co.on_sample = [&](const bus::MotorCommand& m) {
    if (m.finger < bus::kFingerCount) cmd_in[m.finger].publish(m);
  };
  co.trigger = &wake;
  bus::Reader<bus::MotorCommand> commands(p, co);
  bus::ReaderOptions<bus::TrajectoryWindow> wo;
  wo.on_sample = [&](const bus::TrajectoryWindow& m) {
    if (m.finger < bus::kFingerCount) win_in[m.finger].publish(m);
  };
  bus::Reader<bus::TrajectoryWindow> windows(p, wo);
  bus::Writer<bus::SimClock> clock(p);
  bus::Writer<bus::FingerState> state(p);

  // Start when the controllers and the trajectory node are matched (they publish only on
  // our clock, so nothing is lost before).
  const auto start_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(o.start_timeout_s));
  while (!(commands.status().matched() >= 1 && windows.status().matched() >= 1 &&
           state.status().matched() >= 1 && clock.status().matched() >= 1)) {
    if (Clock::now() > start_deadline || ctx.stop.load()) {
      std::cerr << "digitus-test-hand: peers not matched within " << o.start_timeout_s << " s\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let every endpoint match
  std::ofstream csv;
  if (!o.csv.empty()) {
    csv.open(o.csv);
    csv << "t,finger,setpoint,position,duty,current,energy\n";
  }
  int missing = 0;
  double worst_err = 0.0;
  std::array<bus::TrajectoryWindow, bus::kFingerCount> win{};
  std::array<bool, bus::kFingerCount> have_win{};
  // Equivalence: the duty of every tick recomputed here by a controller of the same design
  // (defaults of the finger node), from the same y(k) and the window of tick k, as
  // sim::run_closed_loop does offline. The transport must not change the control.
  std::array<std::unique_ptr<controller::FingerController>, bus::kFingerCount> twin;
  if (!o.model.empty()) {
    const auto m = controller::load_model(o.model);
    for (std::size_t i = 0; i < fingers.size(); ++i) {
      twin[fingers[i]] = controller::make_controller(controller::ControllerKind::kGpcPreview, m);
      twin[fingers[i]]->reset(plant[i].measured_deg(), 0.0);
    }
  }
  double worst_duty_diff = 0.0;
  int not_equal = 0;
  std::array<double, bus::kFingerCount> sq_err{};
  std::array<int, bus::kFingerCount> n_err{};
  const int kill_tick = o.kill_at_s >= 0 ? static_cast<int>(std::lround(o.kill_at_s / ts)) : -1;
  std::array<double, bus::kFingerCount> y_after_kill{}, max_drift{}, max_step{}, y_prev{};
  std::array<double, bus::kFingerCount> applied{};  // duty held over the last tick
  const auto t0 = Clock::now();
  const auto ts_dur =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(ts));
  for (int k = 0; k < o.ticks && !ctx.stop.load(); ++k) {
    const auto tick = static_cast<std::uint64_t>(k);
    const auto tick_start = t0 + k * ts_dur;
    if (o.wall) std::this_thread::sleep_until(tick_start);
    if (k == kill_tick && o.kill_pid > 0) {
      ::kill(o.kill_pid, SIGKILL);
      std::printf("tick %d: SIGKILL to pid %d\n", k, o.kill_pid);
    }
    bus::SimClock c;
    c.tick = tick;
    c.seq = tick + 1;
    c.sim_time_s = k * ts;
    c.stamp_ns = node::now_ns();
    (void)clock.write(c);
    for (std::size_t i = 0; i < fingers.size(); ++i) {
      bus::FingerState s;
      s.finger = fingers[i];
      s.tick = tick;
      s.seq = tick + 1;
      s.position_deg = plant[i].measured_deg();
      s.velocity_deg_s = plant[i].velocity_deg_s();
      s.current_a = plant[i].current_a();
      s.applied_duty_pct = applied[fingers[i]];
      s.stamp_ns = node::now_ns();
      (void)state.write(s);
    }
    std::array<double, bus::kFingerCount> duty{};
    std::array<bool, bus::kFingerCount> got{};
    const auto deadline =
        o.wall ? tick_start + std::chrono::duration_cast<Clock::duration>(0.8 * ts_dur)
               : Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(o.tick_timeout_s));
    (void)wake.wait_until(deadline, [&] {
      bool all = true;
      for (auto f : fingers) {
        bus::MotorCommand m;
        if (cmd_in[f].latest(m) && (m.tick == tick || (o.wall && m.tick + 1 == tick))) {
          got[f] = true;
          duty[f] = m.duty_pct;
        }
        if (twin[f]) {  // also wait for the window of tick k (it travels on another path)
          bus::TrajectoryWindow w;
          all = all && win_in[f].latest(w) && w.tick == tick;
        }
        all = all && got[f];
      }
      return all;
    });
    for (std::size_t i = 0; i < fingers.size(); ++i) {
      const auto f = fingers[i];
      if (!got[f]) ++missing;
      bus::TrajectoryWindow w;
      if (win_in[f].latest(w)) {
        win[f] = w;
        have_win[f] = true;
      }
      double sp = std::nan("");
      if (have_win[f] && win[f].tick <= tick && tick - win[f].tick < win[f].setpoints_deg.size)
        sp = win[f].setpoints_deg[tick - win[f].tick];
      const double y = plant[i].measured_deg();
      if (twin[f]) {
        double u_ref = 0.0;
        const bool exact = have_win[f] && win[f].tick == tick;
        if (exact) {
          std::array<double, bus::kMaxWindow> wr{};
          const int n = 21;  // w(k) + 20 future set points, the node's preview
          for (int j = 0; j < n; ++j)
            wr[static_cast<std::size_t>(j)] = win[f].setpoints_deg[std::min<std::uint32_t>(
                static_cast<std::uint32_t>(j), win[f].setpoints_deg.size - 1)];
          (void)twin[f]->step(y, wr.data(), n, u_ref);
        }
        const double diff = std::fabs(u_ref - duty[f]);
        worst_duty_diff = std::max(worst_duty_diff, exact ? diff : INFINITY);
        if (!exact || !got[f] || diff > 1e-9) ++not_equal;
      }
      if (csv) {
        csv << k * ts << ',' << bus::finger_name(f) << ',' << sp << ',' << y << ',' << duty[f]
            << ',' << plant[i].current_a() << ',' << plant[i].energy_j() << '\n';
      }
      if (std::isfinite(sp)) {
        worst_err = std::max(worst_err, std::fabs(sp - y));
        sq_err[f] += (sp - y) * (sp - y);
        ++n_err[f];
      }
      if (kill_tick >= 0 && k >= kill_tick) {
        if (k > kill_tick) max_step[f] = std::max(max_step[f], std::fabs(y - y_prev[f]));
        if (k == kill_tick + 10) y_after_kill[f] = y;
        if (k > kill_tick + 10)
          max_drift[f] = std::max(max_drift[f], std::fabs(y - y_after_kill[f]));
      }
      y_prev[f] = y;
      (void)plant[i].step(duty[f], ts);  // zero-order hold of u(k) over [k, k+1)
      applied[f] = duty[f];
    }
  }
  // Final checks.
  int failures = 0;
  if (kill_tick >= 0) {
    for (auto f : fingers) {
      const bool ok = max_drift[f] <= o.hold_tol && max_step[f] <= o.hold_tol;
      std::printf("%s after the kill: drift %.2f deg, largest step %.2f deg (max %.2f): %s\n",
                  bus::finger_name(f).data(), max_drift[f], max_step[f], o.hold_tol,
                  ok ? "ok" : "FAIL");
      if (!ok) ++failures;
    }
  }
  std::stringstream ss(o.expects);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw ConfigError("--expect wants finger=deg, got " + item);
    const auto id = parse_list(item.substr(0, eq)).at(0);
    const double want = std::stod(item.substr(eq + 1));
    for (std::size_t i = 0; i < fingers.size(); ++i) {
      if (fingers[i] != id) continue;
      const double y = plant[i].measured_deg();
      const bool ok = std::fabs(y - want) <= o.tolerance;
      std::printf("%s: final %.2f deg, expected %.2f +- %.2f: %s\n", bus::finger_name(id).data(), y,
                  want, o.tolerance, ok ? "ok" : "FAIL");
      if (!ok) ++failures;
    }
  }
  for (auto f : fingers) {
    const double rmse = n_err[f] ? std::sqrt(sq_err[f] / n_err[f]) : INFINITY;
    const bool ok = o.max_rmse <= 0 || rmse <= o.max_rmse;
    std::printf("%s: rmse(w - y) %.2f deg over %d ticks (max %.2f): %s\n",
                bus::finger_name(f).data(), rmse, n_err[f], o.max_rmse, ok ? "ok" : "FAIL");
    if (!ok) ++failures;
  }
  if (!o.model.empty()) {
    std::printf("equivalence: %d of %d duties differ by > 1e-9 (worst %.3g)\n", not_equal,
                o.ticks * static_cast<int>(fingers.size()), worst_duty_diff);
    if (not_equal > 0) ++failures;
  }
  std::printf("ticks %d, missing commands %d (allowed %d), worst |w - y| %.2f deg\n", o.ticks,
              missing, o.max_missing, worst_err);
  if (missing > o.max_missing) ++failures;
  return failures == 0 ? 0 : 1;
}
}  // namespace

int main(int argc, char** argv) {
  node::NodeCli cli("digitus-test-hand", "test stand-in for gateway + plant (lockstep)");
  Options o;
  cli.app().add_option("--fingers", o.fingers, "active fingers a,b");
  cli.app().add_option("--ticks", o.ticks, "ticks to run");
  cli.app().add_option("--csv", o.csv, "log file");
  cli.app().add_option("--write-model", o.write_model, "write the finger model file and exit");
  cli.app().add_option("--expect", o.expects, "finger=deg,... final positions");
  cli.app().add_option("--equivalence", o.model,
                       "MODEL.json: recompute each duty in-process (gpc_preview), equal to 1e-9");
  cli.app().add_flag("--wall", o.wall, "real time at Ts instead of lockstep");
  cli.app().add_option("--kill-pid", o.kill_pid, "SIGKILL this pid at --kill-at-s");
  cli.app().add_option("--kill-at-s", o.kill_at_s, "s; then check that the fingers hold");
  cli.app().add_option("--hold-tolerance", o.hold_tol, "deg");
  cli.app().add_option("--tolerance", o.tolerance, "deg");
  cli.app().add_option("--tick-timeout", o.tick_timeout_s, "s to wait for a tick's commands");
  cli.app().add_option("--max-rmse", o.max_rmse, "deg, per finger (0: no check)");
  cli.app().add_option("--max-missing", o.max_missing, "missing commands allowed");
  return cli.run(argc, argv, [&](const node::NodeContext& ctx) { return run(ctx, o); });
}
