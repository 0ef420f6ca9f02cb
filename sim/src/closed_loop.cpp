#include "digitus/sim/closed_loop.hpp"

#include <cmath>

namespace digitus::sim {

controller::CarimaModel plant_linear_model(const plant_sim::FingerParams& p,
                                           plant_sim::Posture posture, double ts) {
  const plant_sim::Finger finger(p, posture);
  const plant_sim::LinearApprox la = finger.linear_approx();
  controller::CarimaModel m =
      controller::zoh_integrator_lag(la.gain_deg_per_s_per_pct, la.tau_s, ts);
  m.source = {{"method", "plant_linear_approx"},
              {"gain_deg_per_s_per_pct", la.gain_deg_per_s_per_pct},
              {"tau_s", la.tau_s}};
  return m;
}

RunResult run_closed_loop(const Scenario& sc, controller::ControllerKind kind,
                          const controller::CarimaModel& model,
                          const controller::ControllerConfig& config,
                          const plant_sim::FingerParams& base, const RunOptions& opt) {
  auto ctl = controller::make_controller(kind, model, config);
  plant_sim::Finger plant(sc.plant_params(base), sc.posture, opt.seed);
  plant.reset(sc.reference.at(0.0));
  const int n = sc.ticks();
  RunResult r;
  r.controller = std::string(controller::to_string(kind));
  r.design = ctl->describe();
  r.t.reserve(n);
  r.w.reserve(n);
  r.y.reserve(n);
  r.u.reserve(n);
  r.current.reserve(n);
  r.y_true.reserve(n);
  ctl->reset(plant.measured_deg(), 0.0);
  std::vector<double> window(static_cast<std::size_t>(opt.window) + 1);
  double u_applied = 0.0;  // duty held over the previous tick
  for (int k = 0; k < n; ++k) {
    const double t = k * sc.ts;
    for (int i = 0; i <= opt.window; ++i) window[i] = sc.reference.at((k + i) * sc.ts);
    const double y = plant.measured_deg();
    double u = 0.0;
    (void)ctl->step(y, window.data(), static_cast<int>(window.size()), u);
    if (opt.gateway_limits) {
      // The stack's path: the gateway shapes the command, the finger node feeds what was
      // applied back before the next step (nodes/finger FingerChannel, nodes/gateway).
      const double applied = controller::shape_duty(*opt.gateway_limits, u, u_applied, y).duty;
      if (applied != u) ctl->set_applied_input(applied);
      u = applied;
    }
    u_applied = u;
    r.t.push_back(t);
    r.w.push_back(window[0]);
    r.y.push_back(y);
    r.u.push_back(u);
    r.current.push_back(plant.current_a());
    r.y_true.push_back(plant.true_deg());
    plant.set_load_torque(t >= sc.load_time ? sc.load_nm : 0.0);
    (void)plant.step(u, sc.ts);  // zero-order hold of u(k) over [k, k+1)
  }
  r.energy_j = plant.energy_j();
  controller::MetricsOptions mo;
  mo.move_threshold = sc.move_threshold;
  r.metrics = controller::compute_metrics(r.w, r.y, r.u, sc.ts, r.energy_j, mo);
  r.metrics_true = controller::compute_metrics(r.w, r.y_true, r.u, sc.ts, r.energy_j, mo);
  return r;
}

}  // namespace digitus::sim
