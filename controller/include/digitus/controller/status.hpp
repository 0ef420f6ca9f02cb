#pragma once
// Result of one control step. The per-cycle path never throws; it reports through this.
#include <string_view>

namespace digitus::controller {

enum class [[nodiscard]] StepStatus {
  kOk,             ///< the law's value was returned as is
  kSaturated,      ///< the value was clipped to the output limits (unconstrained law, PID)
  kConstrained,    ///< the QP ran and at least one constraint is active at its solution
  kQpIterLimit,    ///< the QP hit its iteration bound; a feasible, suboptimal value is returned
  kInvalidInput,   ///< a measurement or set point was not finite; the previous output is held
  kDiverged,       ///< the law's output or memory went non-finite: the last finite output is
                   ///< held and the controller restarted bumplessly at (y, that output)
  kQpFailed,       ///< the QP could not factor its working set; its last feasible iterate
                   ///< is used (a value within every limit)
};

constexpr std::string_view to_string(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kSaturated: return "saturated";
    case StepStatus::kConstrained: return "constrained";
    case StepStatus::kQpIterLimit: return "qp_iteration_limit";
    case StepStatus::kInvalidInput: return "invalid_input";
    case StepStatus::kDiverged: return "diverged";
    case StepStatus::kQpFailed: return "qp_factorisation_failed";
  }
  return "unknown";
}

}  // namespace digitus::controller
