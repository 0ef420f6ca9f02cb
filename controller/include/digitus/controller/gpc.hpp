#pragma once
// Generalized predictive control (Clarke, Mohtadi & Tuffs, Automatica 23(2), 1987; the paper's
// section 3.3 and eq. 14) on the CARIMA model of a finger, with preview of future set points.
//
//   J = alpha * sum_{i=N1..N2} (yhat(t+i) - w(t+i))^2 + lambda * sum_{j=1..Nu} du(t+j-1)^2
//
// Prediction in increment form: yhat = G du + f, where G (step-response matrix) is fixed and
// the free response f is linear in the past data p = [y_f(t), y_f(t-1), ...,
// du_f(t-1), du_f(t-2), ...] (signals filtered by 1/T when a T/C polynomial is given). Because
// f = F p, the unconstrained law du(t) = k'(w - F p) = k' w - (k' F) p is precomputed at
// design: a step is two short dot products, no allocation.
//
// Quantization-aware output estimate (optional, GpcParams::quantization = q > 0): a reading y
// of a quantizer with step q only says that the output lies in its cell [y - q/2, y + q/2)
// (Curry, "Estimation and Control with Quantized Measurements", MIT Press 1970). The law then
// runs on y_est = the model's one-step prediction yhat(t|t-1) projected onto that cell,
// instead of on the cell's centre. The prediction is the deterministic position model
// A_pos yhat = z^-nk B u run on the past estimates and inputs (not the CARIMA predictor): its
// equilibrium is u = 0 for an integrating finger, so inside a cell the law settles at zero
// duty, where stiction holds the finger, instead of cycling between two counts. With q = 0
// (default) the law is the paper's eq. 14 on the raw measurement, unchanged.
//
// The constrained variant (duty limits and rate limits over the control horizon) solves a
// small QP every step (DenseQp, warm-started from the previous solution shifted by one). When
// no constraint is active it returns exactly the unconstrained increment.
#include <limits>
#include <memory>

#include <Eigen/Dense>

#include "digitus/controller/carima.hpp"
#include "digitus/controller/qp.hpp"
#include "digitus/controller/status.hpp"

namespace digitus::controller {

struct GpcParams {
  int n1 = 1;             ///< first predicted sample in the cost
  int n2 = 50;            ///< last predicted sample (prediction horizon)
  int nu = 10;            ///< control horizon (number of free increments)
  double alpha = 0.8;     ///< weight of the tracking error
  double lambda = 1.0;    ///< weight of the input increments
  int preview = 20;       ///< future set points used from the window; 0 = no future information
  double u_min = -100.0;  ///< duty limits, % (clip for the unconstrained law, QP bounds else)
  double u_max = 100.0;
  double du_max = std::numeric_limits<double>::infinity();  ///< |du| per sample (constrained)
  bool constrained = false;  ///< solve the QP with u and du limits every step
  int qp_max_iterations = 50;
  /// Quantization step of the measured output (e.g. 360 / 250 deg for a 250-count encoder);
  /// > 0: the law runs on the quantization-aware output estimate (see above); 0: off.
  double quantization = 0.0;
  /// Throws ConfigError naming the field and its allowed range.
  void validate() const;
};

class Gpc {
 public:
  /// Design time: builds G, F, the gain and (if constrained) the QP. Throws ModelError or
  /// ConfigError. The model's C polynomial is used as the T filter.
  Gpc(const CarimaModel& model, const GpcParams& params = {});

  /// Bumpless (re)start: the plant is taken as at rest at output y with input u.
  void reset(double y, double u);

  /// One control step at tick t. `y` is the measured output y(t); `window[0..n-1]` holds the
  /// set points w(t), w(t+1), ... (n >= 1). Beyond min(n - 1, preview) the last value is held;
  /// with preview = 0 w(t) is held over the horizon. Writes the input u(t) to `u`.
  /// No allocation, never throws; on non-finite input holds the previous u; a non-finite
  /// result or memory is contained (kDiverged): u is then the last output, held.
  StepStatus step(double y, const double* window, int n, double& u);

  /// Tells the controller the input actually applied (e.g. after a gateway clamp), so the
  /// increments it remembers match the plant's.
  void set_applied_input(double u_applied);

  [[nodiscard]] const GpcParams& params() const { return params_; }
  [[nodiscard]] const CarimaModel& model() const { return model_; }
  /// First row of (alpha G'G + lambda I)^-1 alpha G': du(t) = gain' (w - f).
  [[nodiscard]] const Eigen::RowVectorXd& gain() const { return k_; }
  /// Step-response matrix G ((N2 - N1 + 1) x Nu).
  [[nodiscard]] const Eigen::MatrixXd& g_matrix() const { return g_; }
  /// Free response f = F p for the current past data (N2 - N1 + 1 values). Allocates: for
  /// tests and diagnostics only.
  [[nodiscard]] Eigen::VectorXd free_response() const;
  /// The set-point vector w(t+N1..t+N2) used by the last step (for tests and diagnostics).
  [[nodiscard]] const Eigen::VectorXd& last_reference() const { return w_; }
  /// The optimal increment sequence of the last step (constrained variant only; else empty).
  [[nodiscard]] const Eigen::VectorXd& last_increments() const { return x_; }
  [[nodiscard]] double last_input() const { return u_prev_; }
  /// The output the last step's law used: y, or with quantization > 0 the estimate y_est.
  [[nodiscard]] double last_output_estimate() const { return y_used_; }
  /// Steps that returned kDiverged.
  [[nodiscard]] std::uint64_t divergences() const { return diverged_; }

 private:
  void fill_reference(const double* window, int n);
  /// Containment of a non-finite step: holds `last` (the last output, 0 if it is not a valid
  /// one), restarts at rest at (y, last), counts it. Returns kDiverged.
  StepStatus diverged(double y, double last, double& u);
  void push_output(double y);
  void push_increment(double du);

  CarimaModel model_;
  GpcParams params_;
  Poly at_;        // A tilde = A_pos * Delta
  Poly t_;         // T filter (model C)
  int ny_ = 0;     // past filtered outputs kept
  int nd_ = 0;     // past filtered increments kept
  Eigen::MatrixXd g_, f_;      // step-response matrix, free-response map
  Eigen::RowVectorXd k_, kf_;  // gain and gain * F
  Eigen::VectorXd past_;       // p = [y_f(t..t-ny+1), du_f(t-1..t-nd)]
  Eigen::VectorXd w_;          // reference over N1..N2
  double u_prev_ = 0.0;          // u(t), the last input returned (or applied)
  double u_before_ = 0.0;        // u(t-1)
  double last_filter_mem_ = 0.0; // filter-memory part of the last du_f
  // Quantization-aware estimate: yhat(t+1|t) of A_pos y = z^-nk B u on past estimates/inputs.
  void predict_next();
  Eigen::VectorXd qa_, qb_;          // A_pos, B
  Eigen::VectorXd ye_hist_, u_hist_;  // y_est(t), y_est(t-1), ...; u(t), u(t-1), ...
  double pred_next_ = 0.0;
  bool pred_valid_ = false;
  double y_used_ = 0.0;
  std::uint64_t diverged_ = 0;
  // Constrained variant.
  std::unique_ptr<DenseQp> qp_;
  Eigen::MatrixXd qp_g_;        // alpha G'
  Eigen::VectorXd f_now_, e_, qp_lin_, qp_b_, x_;
  Eigen::VectorXi warm_;  // previous working set, shifted one sample
  int n_warm_ = 0;
};

}  // namespace digitus::controller
