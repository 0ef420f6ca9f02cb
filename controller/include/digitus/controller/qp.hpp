#pragma once
// A compact dense convex QP solver for the constrained GPC:
//   minimise 1/2 x' H x + g' x   subject to   A x <= b,
// with H symmetric positive definite and fixed at design time (its inverse is cached).
// Method: primal active set (Nocedal & Wright, Numerical Optimization, 2nd ed., Alg. 16.3),
// range-space solution of each equality-constrained subproblem. Its iterates stay feasible, so
// stopping at the iteration bound still returns a feasible (suboptimal) point.
// Limits: meant for small problems (n <= ~30, m <= ~120); a feasible start must be supplied
// (for GPC, x = 0 keeps the previous input and is always feasible); no equality constraints.
#include <Eigen/Dense>

namespace digitus::controller {

struct QpResult {
  int iterations = 0;
  int active = 0;          ///< size of the final working set
  bool converged = false;  ///< KKT conditions met (false: iteration bound hit, or failed)
  /// The working set's S could not be factored (numerically dependent rows, or non-finite
  /// data): the solve stopped at its last feasible iterate.
  bool factor_failed = false;
};

class DenseQp {
 public:
  /// Design time: caches H^-1 and sizes every buffer for n variables and m constraints.
  DenseQp(const Eigen::MatrixXd& h, const Eigen::MatrixXd& a, int max_iterations = 50);

  /// Solves from the feasible start x (in/out). g and b change every call; no allocation.
  /// `warm[0..n_warm-1]` are constraints to start the working set with (e.g. the previous
  /// solution's, shifted); those not active at x or linearly dependent on the others are
  /// skipped.
  QpResult solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                 const int* warm = nullptr, int n_warm = 0);
  /// Constraint indices of the last solution's working set.
  [[nodiscard]] const int* working_set() const { return working_.data(); }

  [[nodiscard]] int variables() const { return static_cast<int>(h_inv_.rows()); }
  [[nodiscard]] int constraints() const { return static_cast<int>(a_.rows()); }

 private:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  void add_to_working_set(int i, int& w);
  void drop_from_working_set(int k, int& w);

  Eigen::MatrixXd h_, h_inv_;
  RowMatrix a_;  // row-major: the solver reads constraint rows
  int max_iterations_;
  // Working storage, sized at construction.
  Eigen::VectorXi working_;        // indices of the working set
  Eigen::VectorXi in_working_;     // 1 if constraint i is in the working set
  Eigen::MatrixXd hinv_at_;        // H^-1 A_W', kept in step with the working set
  Eigen::MatrixXd s_;              // A_W H^-1 A_W', likewise
  Eigen::MatrixXd chol_;           // Cholesky factor of S (lower), in place, no allocation
  Eigen::VectorXd q_, p_, mu_, rhs_, ax_, ap_;
  /// Factors the leading w x w block of S into chol_; false when S is not (numerically)
  /// positive definite, i.e. the working set is linearly dependent.
  bool factor_working_set(int w);
  /// mu = S^-1 rhs for the leading w entries (chol_ must hold the factor).
  void solve_working_set(int w);
};

}  // namespace digitus::controller
