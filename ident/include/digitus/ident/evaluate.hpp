#pragma once
// Model evaluation: fit % (NRMSE, as MATLAB's `compare`), simulation and one-step prediction,
// residual tests (as MATLAB's `resid`), poles and zeros.
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "digitus/ident/methods.hpp"

namespace digitus::ident {

/// 100 (1 - ||y - yhat|| / ||y - mean(y)||). Throws DataError on a size mismatch or constant y.
double fit_percent(const Eigen::VectorXd& y, const Eigen::VectorXd& yhat);

/// Infinite-horizon simulated output z^-nk B/A u from a zero state.
Eigen::VectorXd simulate(const Estimate& m, const Eigen::VectorXd& u);

/// Simulated output from the initial state that fits y best (least squares; MATLAB compare's
/// estimated initial condition): the zero-state response plus the best combination of the
/// model's free responses. Non-finite when the model is unstable enough to overflow.
Eigen::VectorXd simulate_estimated_x0(const Estimate& m, const Eigen::VectorXd& y,
                                      const Eigen::VectorXd& u);

/// One-step-ahead prediction yhat = y - e, e = D (A y - z^-nk B u) / C, zero initial state.
Eigen::VectorXd predict_one_step(const Estimate& m, const Eigen::VectorXd& y,
                                 const Eigen::VectorXd& u);

/// Integrates simulated increments back to a position: y_0 + cumulative sum (restores the
/// integrator removed by `difference`, paper section 4.1.2).
Eigen::VectorXd integrate(const Eigen::VectorXd& increments, double y0);

/// Residual whiteness and independence tests (Ljung 1999, section 16.6; MATLAB `resid`).
struct ResidualAnalysis {
  int max_lag = 25;
  double bound = 0.0;           ///< 99 % confidence bound 2.58 / sqrt(N) on normalised correlations
  Eigen::VectorXd autocorr;     ///< r_ee(k) / r_ee(0), k = 0..max_lag
  Eigen::VectorXd crosscorr;    ///< r_eu(k) / sqrt(r_ee(0) r_uu(0)), k = -max_lag..max_lag
  bool whiteness_ok = false;    ///< every |autocorr(k)|, k >= 1, within the bound
  bool independence_ok = false; ///< every |crosscorr(k)| within the bound
};
ResidualAnalysis analyse_residuals(const Eigen::VectorXd& e, const Eigen::VectorXd& u,
                                   int max_lag = 25);

/// Roots in z of A (poles) and B (zeros), via controller::roots.
std::vector<std::complex<double>> poles(const Estimate& m);
std::vector<std::complex<double>> zeros(const Estimate& m);

}  // namespace digitus::ident
