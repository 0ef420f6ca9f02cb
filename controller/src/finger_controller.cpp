#include "digitus/controller/finger_controller.hpp"

#include <cmath>

#include "digitus/common/error.hpp"

namespace digitus::controller {
namespace {

class GpcController final : public FingerController {
 public:
  GpcController(ControllerKind kind, const CarimaModel& m, const GpcParams& p)
      : kind_(kind), gpc_(m, p) {}
  StepStatus step(double y, const double* window, int n, double& u) override {
    return gpc_.step(y, window, n, u);
  }
  void reset(double y, double u) override { gpc_.reset(y, u); }
  void set_applied_input(double u) override { gpc_.set_applied_input(u); }
  ControllerKind kind() const override { return kind_; }
  nlohmann::json describe() const override {
    const auto& p = gpc_.params();
    return {{"controller", to_string(kind_)}, {"n1", p.n1}, {"n2", p.n2}, {"nu", p.nu},
            {"alpha", p.alpha}, {"lambda", p.lambda}, {"preview", p.preview},
            {"constrained", p.constrained}, {"u_min", p.u_min}, {"u_max", p.u_max},
            {"quantization", p.quantization},
            {"t_filter", std::vector<double>(gpc_.model().c.data(),
                                             gpc_.model().c.data() + gpc_.model().c.size())}};
  }

 private:
  ControllerKind kind_;
  Gpc gpc_;
};

class PidController final : public FingerController {
 public:
  PidController(ControllerKind kind, const PidParams& p, const UltimatePoint& up)
      : kind_(kind), pid_(p), up_(up) {}
  StepStatus step(double y, const double* window, int n, double& u) override {
    if (window == nullptr || n < 1) {
      u = last_u_;
      return StepStatus::kInvalidInput;
    }
    const StepStatus s = pid_.step(window[0], y, u);
    last_u_ = u;
    return s;
  }
  void reset(double y, double u) override {
    pid_.reset(y, y, u);
    last_u_ = u;
  }
  void set_applied_input(double u) override {
    pid_.set_applied_output(u);
    last_u_ = u;
  }
  ControllerKind kind() const override { return kind_; }
  nlohmann::json describe() const override {
    const auto& p = pid_.params();
    nlohmann::json j = {{"controller", to_string(kind_)}, {"kp", p.kp}, {"ti", p.ti},
                        {"td", p.td}, {"n", p.n}, {"ku", up_.ku}, {"tu", up_.tu},
                        {"u_min", p.u_min}, {"u_max", p.u_max},
                        {"anti_windup", p.conditional_integration
                                            ? "back-calculation + conditional integration"
                                            : "back-calculation"}};
    if (std::isfinite(p.stop_min)) j["stop_min"] = p.stop_min;
    if (std::isfinite(p.stop_max)) j["stop_max"] = p.stop_max;
    return j;
  }

 private:
  ControllerKind kind_;
  Pid pid_;
  UltimatePoint up_;
  double last_u_ = 0;
};

}  // namespace

ControllerKind parse_controller_kind(std::string_view name) {
  if (name == "pid") return ControllerKind::kPid;
  if (name == "pi") return ControllerKind::kPi;
  if (name == "gpc") return ControllerKind::kGpc;
  if (name == "gpc_preview") return ControllerKind::kGpcPreview;
  throw ConfigError("unknown controller \"" + std::string(name) +
                    "\"; allowed: pid, pi, gpc, gpc_preview");
}

std::string_view to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::kPid: return "pid";
    case ControllerKind::kPi: return "pi";
    case ControllerKind::kGpc: return "gpc";
    case ControllerKind::kGpcPreview: return "gpc_preview";
  }
  return "unknown";
}

std::unique_ptr<FingerController> make_controller(ControllerKind kind, const CarimaModel& model,
                                                  const ControllerConfig& config) {
  switch (kind) {
    case ControllerKind::kGpc:
    case ControllerKind::kGpcPreview: {
      GpcParams p = config.gpc;
      p.u_min = config.u_min;
      p.u_max = config.u_max;
      if (kind == ControllerKind::kGpc) p.preview = 0;
      CarimaModel m = model;
      if (!config.t_filter.empty()) {
        m.c = Eigen::Map<const Eigen::VectorXd>(config.t_filter.data(),
                                                static_cast<Eigen::Index>(config.t_filter.size()));
      }
      return std::make_unique<GpcController>(kind, m, p);
    }
    case ControllerKind::kPid:
    case ControllerKind::kPi: {
      const UltimatePoint up = ultimate_point(model);
      PidParams p = ziegler_nichols(up, kind == ControllerKind::kPid ? ZnRule::kPID : ZnRule::kPI,
                                    model.ts);
      p.u_min = config.u_min;
      p.u_max = config.u_max;
      p.stop_min = config.stop_min_deg;
      p.stop_max = config.stop_max_deg;
      return std::make_unique<PidController>(kind, p, up);
    }
  }
  throw ConfigError("make_controller: unknown controller kind");
}

}  // namespace digitus::controller
