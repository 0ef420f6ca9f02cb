#include "digitus/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "digitus/common/error.hpp"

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
  r.energy_tick.reserve(n);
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
    const double e0 = plant.energy_j();
    (void)plant.step(u, sc.ts);  // zero-order hold of u(k) over [k, k+1)
    r.energy_tick.push_back(plant.energy_j() - e0);
  }
  r.energy_j = plant.energy_j();
  controller::MetricsOptions mo;
  mo.move_threshold = sc.move_threshold;
  r.metrics = controller::compute_metrics(r.w, r.y, r.u, sc.ts, r.energy_j, mo);
  r.metrics_true = controller::compute_metrics(r.w, r.y_true, r.u, sc.ts, r.energy_j, mo);
  r.phases = phase_metrics(sc, r);
  r.steady_hold = window_metrics(sc.steady_hold, sc.ts, r);
  return r;
}

namespace {

PhaseMetrics ticks_metrics(const Phase& p, double ts, const RunResult& r, std::size_t first,
                           std::size_t last) {
  const std::size_t n = r.u.size();
  if (r.w.size() != n || r.y.size() != n || r.energy_tick.size() != n)
    throw DataError("phase_metrics: the run's w, y, u and energy_tick differ in length");
  PhaseMetrics m;
  m.name = p.name;
  m.t0 = p.t0;
  m.t1 = p.t1;
  last = std::min(last, n);
  for (std::size_t k = first; k < last; ++k) {
    m.iae += std::abs(r.w[k] - r.y[k]) * ts;
    m.energy_j += r.energy_tick[k];
    m.mean_abs_du += std::abs(r.u[k] - (k > 0 ? r.u[k - 1] : 0.0));
    m.u_mean += r.u[k];
  }
  m.ticks = static_cast<int>(last > first ? last - first : 0);
  if (m.ticks > 0) {
    m.mean_abs_du /= m.ticks;
    m.u_mean /= m.ticks;
    for (std::size_t k = first; k < last; ++k)
      m.u_max_dev = std::max(m.u_max_dev, std::abs(r.u[k] - m.u_mean));
  }
  return m;
}

}  // namespace

std::vector<PhaseMetrics> phase_metrics(const Scenario& sc, const RunResult& r) {
  const auto ranges = sc.phase_ticks();
  std::vector<PhaseMetrics> out;
  for (std::size_t i = 0; i < ranges.size(); ++i)
    out.push_back(ticks_metrics(sc.phases[i], sc.ts, r, static_cast<std::size_t>(ranges[i].first),
                                static_cast<std::size_t>(ranges[i].second)));
  return out;
}

PhaseMetrics window_metrics(const Phase& p, double ts, const RunResult& r) {
  const long first = std::max(0L, std::lround(p.t0 / ts));
  const long last = std::max(first, std::lround(p.t1 / ts));
  return ticks_metrics(p, ts, r, static_cast<std::size_t>(first), static_cast<std::size_t>(last));
}

nlohmann::json to_json(const PhaseMetrics& m) {
  return {{"t0", m.t0},
          {"t1", m.t1},
          {"ticks", m.ticks},
          {"iae", m.iae},
          {"energy_j", m.energy_j},
          {"mean_abs_du", m.mean_abs_du},
          {"u_mean", m.u_mean},
          {"u_max_dev", m.u_max_dev}};
}

double encoder_reading(const plant_sim::FingerParams& p, double deg) {
  // As plant_sim::Finger::update_encoder: counts = floor(deg * cpt / 360 + 0.5).
  return std::floor(deg * p.counts_per_turn / 360.0 + 0.5) * 360.0 / p.counts_per_turn;
}

}  // namespace digitus::sim
