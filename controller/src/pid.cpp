#include "digitus/controller/pid.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/controller/carima.hpp"

namespace digitus::controller {

void PidParams::validate() const {
  auto bad = [](const std::string& m) { throw ConfigError("PID parameter " + m); };
  if (!std::isfinite(kp)) bad("kp must be finite");
  if (!(ti > 0)) bad("ti must be > 0 (inf disables the integral), got " + std::to_string(ti));
  if (!(td >= 0) || !std::isfinite(td)) bad("td must be >= 0, got " + std::to_string(td));
  if (!(n > 0)) bad("n (derivative filter) must be > 0, got " + std::to_string(n));
  if (!(tt >= 0)) bad("tt must be >= 0, got " + std::to_string(tt));
  if (!(ts > 0) || !std::isfinite(ts)) bad("ts must be > 0, got " + std::to_string(ts));
  if (!(u_min < u_max)) bad("u_min < u_max required");
  if (std::isnan(stop_min) || std::isnan(stop_max) || !(stop_min < stop_max))
    bad("stop_min < stop_max required (+-inf: no stop), got " + std::to_string(stop_min) +
        ", " + std::to_string(stop_max));
}

Pid::Pid(const PidParams& p) : p_(p) {
  p_.validate();
  derive();
}

void Pid::derive() {
  const double h = p_.ts;
  bi_ = std::isfinite(p_.ti) ? p_.kp * h / p_.ti : 0.0;
  ad_ = p_.td > 0 ? p_.td / (p_.td + p_.n * h) : 0.0;
  bd_ = p_.td > 0 ? p_.kp * p_.td * p_.n / (p_.td + p_.n * h) : 0.0;
  double tt = p_.tt;
  if (tt <= 0) tt = p_.td > 0 && std::isfinite(p_.ti) ? std::sqrt(p_.ti * p_.td) : p_.ti;
  ar_ = std::isfinite(tt) && tt > 0 ? std::min(1.0, h / tt) : 0.0;
}

StepStatus Pid::step(double w, double y, double& u) {
  if (!std::isfinite(w) || !std::isfinite(y)) {
    u = u_;
    return StepStatus::kInvalidInput;
  }
  const double pterm = p_.kp * (p_.b * w - y);
  const double d = ad_ * d_ - bd_ * (y - y_old_);
  const double v = pterm + i_ + d;
  // Containment: std::clamp passes NaN through, so a non-finite law value (or an integral
  // or derivative state gone non-finite) is caught before it reaches u or the memory: the
  // last output is held and the law restarted bumplessly at (w, y, u).
  if (!std::isfinite(v)) {
    reset(w, y, u_);
    u = u_;
    return StepStatus::kDiverged;
  }
  d_ = d;
  u_ = std::clamp(v, p_.u_min, p_.u_max);
  // A stop holds the finger when it is there and the law pushes into it: no duty moves it
  // further, so for the anti-windup the output acting is 0 (back-calculation tracks 0) and the
  // error is not integrated (conditional integration).
  const bool at_stop = (y <= p_.stop_min && v < 0.0) || (y >= p_.stop_max && v > 0.0);
  const double acting = at_stop ? 0.0 : u_;
  last_di_ = p_.conditional_integration && at_stop ? 0.0 : bi_ * (w - y);
  i_ += last_di_ + ar_ * (acting - v);
  if (!std::isfinite(i_)) reset(w, y, u_);
  y_old_ = y;
  u = u_;
  return u_ != v ? StepStatus::kSaturated : StepStatus::kOk;
}

void Pid::track(double w, double y, double u_manual) {
  const double pterm = p_.kp * (p_.b * w - y);
  d_ = ad_ * d_ - bd_ * (y - y_old_);
  u_ = std::clamp(u_manual, p_.u_min, p_.u_max);
  i_ = u_ - pterm - d_;  // so that P + I + D = u when automatic resumes
  last_di_ = 0.0;
  y_old_ = y;
}

void Pid::set_applied_output(double u_applied) {
  if (!std::isfinite(u_applied)) return;
  // The actuator holds the finger (0 applied for a non-zero output: the gateway's joint guard
  // or a safe hold): the last step's integration is undone when it pushed the same way.
  if (p_.conditional_integration && u_applied == 0.0 &&
      ((u_ > 0.0 && last_di_ > 0.0) || (u_ < 0.0 && last_di_ < 0.0))) {
    i_ -= last_di_;
    last_di_ = 0.0;
  }
  i_ += ar_ * (u_applied - u_);
  u_ = u_applied;
}

void Pid::reset(double w, double y, double u) {
  d_ = 0.0;
  last_di_ = 0.0;
  y_old_ = y;
  u_ = std::clamp(u, p_.u_min, p_.u_max);
  i_ = u_ - p_.kp * (p_.b * w - y);
}

void Pid::set_params(const PidParams& p, double w, double y) {
  p.validate();
  // Bumpless parameter change: keep P + I unchanged at the current signals.
  i_ += p_.kp * (p_.b * w - y) - p.kp * (p.b * w - y);
  p_ = p;
  derive();
}

UltimatePoint ultimate_point(const CarimaModel& model) {
  model.validate(false);
  const Poly ap = model.position_a();
  // Unwrapped phase on a fine grid, then bisection on the bracketing interval.
  constexpr int kGrid = 4000;
  auto g = [&](double w) { return freq_response(ap, model.b, model.nk, w); };
  double prev_w = 1e-6, prev_phase = std::arg(g(prev_w));
  for (int k = 1; k <= kGrid; ++k) {
    const double w = M_PI * k / kGrid;
    double ph = std::arg(g(w));
    while (ph - prev_phase > M_PI) ph -= 2 * M_PI;
    while (ph - prev_phase < -M_PI) ph += 2 * M_PI;
    if (ph <= -M_PI) {
      double lo = prev_w, hi = w, plo = prev_phase;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        double pm = std::arg(g(mid));
        while (pm - plo > M_PI) pm -= 2 * M_PI;
        while (pm - plo < -M_PI) pm += 2 * M_PI;
        if (pm > -M_PI) {
          lo = mid;
          plo = pm;
        } else {
          hi = mid;
        }
      }
      const double w180 = 0.5 * (lo + hi);
      UltimatePoint up;
      up.w180 = w180;
      up.ku = 1.0 / std::abs(g(w180));
      up.tu = 2 * M_PI * model.ts / w180;
      return up;
    }
    prev_w = w;
    prev_phase = ph;
  }
  throw ModelError("ultimate_point: the model's phase never reaches -180 degrees below the "
                   "Nyquist frequency, so Ziegler-Nichols' closed-loop rule does not apply");
}

PidParams ziegler_nichols(const UltimatePoint& up, ZnRule rule, double ts) {
  PidParams p;
  p.ts = ts;
  switch (rule) {
    case ZnRule::kP:
      p.kp = 0.5 * up.ku;
      break;
    case ZnRule::kPI:
      p.kp = 0.45 * up.ku;
      p.ti = up.tu / 1.2;
      break;
    case ZnRule::kPID:
      p.kp = 0.6 * up.ku;
      p.ti = up.tu / 2.0;
      p.td = up.tu / 8.0;
      break;
  }
  return p;
}

}  // namespace digitus::controller
