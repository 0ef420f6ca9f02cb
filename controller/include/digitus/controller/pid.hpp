#pragma once
// Discrete PID / PI with a filtered derivative on the measurement, set-point weighting,
// output limits, anti-windup and bumpless transfer (manual <-> auto and parameter changes).
// Discretisation as in Astrom & Hagglund, "Advanced PID Control" (2006), section 13.4:
// backward difference for D, forward for I.
//   P = kp (b w - y)
//   D = ad D - bd (y - y_old),  ad = Td / (Td + N h),  bd = kp Td N / (Td + N h)
//   v = P + I + D,  u = sat(v)
//   I += c kp h / Ti (w - y) + h / Tt (u_t - v)
// Anti-windup (Astrom & Hagglund 2006, section 3.5 "Integrator windup"), two mechanisms:
// - back-calculation: I tracks u_t, the output that actually acts on the finger: sat(v), the
//   duty the actuator applied (set_applied_output), or 0 while an end stop holds the finger
//   (measurement at stop_min/stop_max and v pushing into it: no duty moves it further);
// - conditional integration: c = 0 while a stop holds the finger, and the last integration is
//   undone when the actuator holds it (applies 0 for a non-zero output, e.g. the gateway's
//   joint guard), so a held finger never charges the integrator. Saturation of the duty
//   itself is left to back-calculation alone.
#include <limits>

#include "digitus/controller/status.hpp"

namespace digitus::controller {

struct CarimaModel;

struct PidParams {
  double kp = 1.0;
  double ti = std::numeric_limits<double>::infinity();  ///< integral time, s (inf: no I)
  double td = 0.0;          ///< derivative time, s (0: PI)
  double n = 10.0;          ///< derivative filter: the D term's bandwidth is N / Td
  double b = 1.0;           ///< set-point weight of the P term
  double tt = 0.0;          ///< anti-windup tracking time, s (0: sqrt(Ti Td), or Ti for PI)
  double ts = 0.01;         ///< sample time, s
  double u_min = -100.0, u_max = 100.0;
  /// Conditional integration while a stop or the actuator holds the finger (see the header
  /// comment); false: back-calculation only.
  bool conditional_integration = true;
  /// Measured positions at (or past) which an end stop holds the finger; +-inf: no stop known.
  /// At a stop, a law value pushing into it is treated as saturated at 0 by the anti-windup.
  double stop_min = -std::numeric_limits<double>::infinity();
  double stop_max = std::numeric_limits<double>::infinity();
  /// Throws ConfigError naming the field.
  void validate() const;
};

class Pid {
 public:
  explicit Pid(const PidParams& p = {});

  /// Automatic mode: one step from set point w and measurement y. Never throws, no allocation;
  /// non-finite input holds the previous output.
  StepStatus step(double w, double y, double& u);

  /// Manual mode: the output follows u_manual, the state tracks it so that returning to
  /// automatic (the next step()) is bumpless.
  void track(double w, double y, double u_manual);

  /// The actuator applied u_applied instead of the last output (e.g. a gateway clamp or joint
  /// guard): the back-calculation term tracks the applied value, as with a measured actuator
  /// output, and (conditional integration) the last step's integration is undone when it
  /// pushed towards the output the actuator did not deliver.
  void set_applied_output(double u_applied);

  /// Bumpless (re)start at rest: output u, measurement y, set point w.
  void reset(double w, double y, double u);

  /// Changes the parameters without a bump in the output (the integral absorbs the P change).
  void set_params(const PidParams& p, double w, double y);

  [[nodiscard]] const PidParams& params() const { return p_; }
  /// The integral state I (for tests and diagnostics).
  [[nodiscard]] double integral() const { return i_; }

 private:
  void derive();
  PidParams p_;
  double bi_ = 0, ad_ = 0, bd_ = 0, ar_ = 0;
  double i_ = 0, d_ = 0, y_old_ = 0, u_ = 0;
  double last_di_ = 0;  // the error integration of the last step (conditional integration)
};

/// Ultimate gain and period of a loop with proportional control (Ziegler & Nichols 1942).
struct UltimatePoint {
  double ku = 0;       ///< gain at which the loop oscillates
  double tu = 0;       ///< period of that oscillation, s
  double w180 = 0;     ///< phase crossover, rad/sample
};

/// From the discrete model's frequency response z^-nk B / A_pos at the first -180 degree
/// phase crossing: Ku = 1 / |G|, Tu = 2 pi Ts / w180. Throws ModelError when the phase never
/// reaches -180 degrees below Nyquist.
UltimatePoint ultimate_point(const CarimaModel& model);

enum class ZnRule { kP, kPI, kPID };

/// The closed-loop Ziegler-Nichols table: P: 0.5 Ku; PI: 0.45 Ku, Ti = Tu / 1.2;
/// PID: 0.6 Ku, Ti = Tu / 2, Td = Tu / 8.
PidParams ziegler_nichols(const UltimatePoint& up, ZnRule rule, double ts);

}  // namespace digitus::controller
