#pragma once
// One interface over the finger controllers the stack offers, so the offline simulator and the
// finger node run the same objects: `pid` and `pi` (Ziegler-Nichols from the model), `gpc`
// (no future information) and `gpc_preview` (future set points from the trajectory window).
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "digitus/controller/carima.hpp"
#include "digitus/controller/gpc.hpp"
#include "digitus/controller/pid.hpp"
#include "digitus/controller/status.hpp"

namespace digitus::controller {

enum class ControllerKind { kPid, kPi, kGpc, kGpcPreview };

/// "pid" | "pi" | "gpc" | "gpc_preview"; throws ConfigError listing the allowed names.
ControllerKind parse_controller_kind(std::string_view name);
std::string_view to_string(ControllerKind k);

struct ControllerConfig {
  GpcParams gpc;  ///< for gpc: preview is forced to 0; for gpc_preview: used as given (20)
  double u_min = -100.0, u_max = 100.0;  ///< duty limits, % (override gpc.u_min/u_max)
  /// T filter of the GPC designs, replacing the model's C; empty: use the model's C.
  /// Default T = (1 - 0.8 z^-1)^2 (Clarke & Mohtadi 1989; Yoon & Clarke 1995): a 250-count
  /// encoder quantizes the finger to 1.44 deg, and with T = 1 that quantization drives the
  /// GPC into +-40..100 % duty chatter at hold (docs/architecture.md, "GPC").
  std::vector<double> t_filter = {1.0, -1.6, 0.64};
  /// End stops as the finger's encoder reads them, deg, for the PID's anti-windup
  /// (PidParams::stop_min/max): a finger held at a stop counts as a saturated actuator.
  /// +-inf: unknown; behind the gateway the joint guard's zero duty reaches the PID through
  /// set_applied_input instead.
  double stop_min_deg = -std::numeric_limits<double>::infinity();
  double stop_max_deg = std::numeric_limits<double>::infinity();
};

/// A per-finger control law: set points in, duty out. step() never throws nor allocates.
class FingerController {
 public:
  virtual ~FingerController() = default;
  /// `window[0..n-1]` = w(t), w(t+1), ...; `y` = measured position y(t); writes duty u(t).
  virtual StepStatus step(double y, const double* window, int n, double& u) = 0;
  /// Bumpless (re)start at rest at output y with input u.
  virtual void reset(double y, double u) = 0;
  /// The duty actually applied when it differs from the one returned (gateway clamps).
  virtual void set_applied_input(double u) = 0;
  [[nodiscard]] virtual ControllerKind kind() const = 0;
  /// Design summary for logs and reports (gains, horizons).
  [[nodiscard]] virtual nlohmann::json describe() const = 0;
};

/// Design time: builds the controller of `kind` for the model (ZN tuning for pid/pi).
std::unique_ptr<FingerController> make_controller(ControllerKind kind, const CarimaModel& model,
                                                  const ControllerConfig& config = {});

}  // namespace digitus::controller
