#pragma once
// Estimation methods (paper section 3.2). All work on one SISO record (y, u), assume a zero
// initial state (detrend first) and return the same Estimate: the deterministic part
// B(z^-1)/A(z^-1) with MATLAB's delay nk, plus the noise polynomial C of
//   A y = z^-nk B u + C e   (ARX: C = 1; ARMAX/PEM: estimated C; OE: C = A, i.e. y = B/A u + e).
// Design-time code: allocates, throws ModelError / DataError with an actionable message.
#include <string>
#include <vector>
#include <utility>

#include <Eigen/Dense>

#include "digitus/controller/poly.hpp"

namespace digitus::ident {

using controller::Poly;

/// Model structure in MATLAB's convention: A has na + 1 coefficients (monic), B has nb,
/// nk samples pass before b0 acts: y(t) = -a1 y(t-1) ... + b0 u(t-nk) + ... + b_{nb-1} u(t-nk-nb+1).
struct Structure {
  int na = 2;
  int nb = 2;
  int nk = 1;
  void validate() const;  ///< na >= 0, nb >= 1, nk >= 0 (ConfigError otherwise)
};

/// N4SID only: how the subspace estimate was made (reported beside the model).
struct SubspaceInfo {
  std::string weighting;        ///< "n4sid" | "moesp" | "cva"
  int order = 0;                ///< state dimension
  std::string order_choice;     ///< "given" or how it was chosen from the singular values
  std::vector<double> order_singular_values;  ///< automatic order: the values it was chosen from
  int horizon = 0;              ///< block rows i of the past and future Hankel matrices
  std::string horizon_choice;   ///< "given" or the automatic rule and its range
  std::vector<std::pair<int, double>> horizon_scores;  ///< automatic: (i, RMS simulation error)
  bool feedthrough = false;     ///< D estimated (b0 acts on u(t - nk) with nk one less)
  bool stabilised = false;      ///< A had a pole on or outside the unit circle and was replaced
  double max_pole_modulus_before = 0.0;  ///< largest pole modulus of the raw subspace A
};

/// Result of one estimation.
struct Estimate {
  Poly a = Poly::Ones(1);  ///< A (OE, BJ: F), monic
  Poly b = Poly::Ones(1);  ///< B
  Poly c = Poly::Ones(1);  ///< noise numerator C (ARX 1, PEM ARMAX C, OE equal to A, BJ C F)
  Poly d = Poly::Ones(1);  ///< noise denominator D (1 except BJ): A y = z^-nk B u + (C/D) e
  int nk = 1;
  Eigen::MatrixXd covariance;  ///< of the parameters [a1..ana, b0..b_{nb-1}(, c1.., d1..)], may be empty
  double noise_variance = 0.0; ///< mean squared residual of the criterion minimised
  double condition = 1.0;      ///< condition number of the regressor / Jacobian (R factor)
  int iterations = 0;          ///< iterative methods: iterations taken
  std::vector<double> singular_values;  ///< N4SID: singular values of the weighted projection
  SubspaceInfo subspace;                ///< N4SID only
  std::vector<std::string> warnings;    ///< conditioning, non-convergence, stabilisation
};

/// ARX by least squares on the QR factorisation of the regressor (no normal equations).
/// Warns when the condition number of R exceeds 1e8. Covariance: sigma^2 (R^T R)^-1.
Estimate arx(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s);

/// Instrumental-variable ARX (Ljung 1999, section 7.6; Young's simplified refined IV): the
/// instruments are the lagged outputs of the noise-free simulation of the previous estimate
/// (start: ARX), data and instruments prefiltered by 1/A, repeated `iterations` times.
/// Consistent when the equation error is coloured (e.g. differenced quantized position).
Estimate iv(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s,
            int iterations = 3);

/// Options of the iterative (Levenberg–Marquardt) prediction-error searches.
struct SearchOptions {
  int max_iterations = 60;
  double tolerance = 1e-6;  ///< stop when the relative cost decrease is below this
  bool iv_start = true;     ///< OE: start from IV (else ARX)
};

/// Output error: minimises sum (y - B/F u)^2 by Levenberg–Marquardt (paper eq. for V_OE,
/// section 3.2.1); F (returned as `a`) is kept strictly stable (unstable steps are rejected).
Estimate oe(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s,
            const SearchOptions& opt = {});

/// PEM for ARMAX A y = B u + C e (paper section 3.2.2): start by Hannan–Rissanen (long ARX for
/// the innovations, then linear regression), refine by Levenberg–Marquardt on the prediction
/// error e = (A y - B u)/C with C kept stable. nc = 0 gives ARX.
Estimate pem_armax(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s, int nc,
                   const SearchOptions& opt = {});

/// Box–Jenkins y = z^-nk B/F u + C/D e (Ljung 1999, eq. 4.31; the PEM family's general
/// SISO member): F has s.na + 1 coefficients, B s.nb, C nc + 1, D nd + 1 (all monic but B).
/// Start: OE for B/F, then Hannan–Rissanen for the ARMA noise model of the OE residual;
/// refined by Levenberg–Marquardt on e = D/C (y - B/F u) with F and C kept stable.
/// Returns a = F, b = B, c = C F and d = D (so that e = D (A y - B u) / C as for every method);
/// covariance ordered [f1.., b0.., c1.., d1..].
Estimate box_jenkins(const Eigen::VectorXd& y, const Eigen::VectorXd& u, const Structure& s,
                     int nc, int nd, const SearchOptions& opt = {});

/// Weighting of the oblique projection before its SVD (Van Overschee & De Moor 1996,
/// theorem 4.1 and section 4.3.4): N4SID W1 = I, W2 = I; MOESP W1 = I, W2 = projector on the
/// orthogonal complement of the future inputs; CVA W1 = ((Yf/Uf-perp)(Yf/Uf-perp)^T)^-1/2,
/// W2 as MOESP. MOESP is the default (measured: docs/identification.md).
enum class SubspaceWeighting { kN4sid, kMoesp, kCva };
std::string to_string(SubspaceWeighting w);
/// "n4sid" | "moesp" | "cva" (ConfigError otherwise).
SubspaceWeighting weighting_from_string(const std::string& s);

/// N4SID options (Van Overschee & De Moor 1994, 1996).
struct N4sidOptions {
  int order = 0;      ///< state dimension; 0 = from the largest gap of the log canonical
                      ///< correlations (the CVA singular values) at horizon 2 max_order
  int max_order = 8;  ///< upper bound for the automatic order
  int horizon = 0;    ///< block rows i (> order); 0 = automatic: the i in order+1..max_horizon
                      ///< with the least simulation error on the identification data
  int max_horizon = 0;  ///< automatic horizon's upper bound; 0 = order + 10
  SubspaceWeighting weighting = SubspaceWeighting::kMoesp;
  bool feedthrough = false;  ///< estimate D (MATLAB's nk = 0 for the model's own delay)
  bool stabilise = true;     ///< replace an unstable A by Maciejowski's stable estimate
  void validate() const;     ///< ConfigError naming the field
};

/// Subspace identification: block Hankel matrices of u and y, LQ of [Uf; Up; Yp; Yf] (Cholesky
/// of the Gram matrix when well conditioned, else blocked QR), oblique projection Yf /_Uf Wp
/// weighted by W1/W2 (opt.weighting), SVD -> extended observability matrix Gamma, A from its
/// shift invariance (stabilised if needed, Maciejowski 1995), then B (and D) and the initial
/// state by linear least squares on the data with the poles fixed. The model is
/// z^-nk B/A u with nb = order coefficients (strictly proper, nk >= 1) or order + 1 with
/// feedthrough (b0 = D, nk >= 0). estimate.subspace says how the order and horizon were chosen.
/// Throws DataError (constant or not persistently exciting input, too few samples for the
/// horizon), ConfigError (horizon <= order), ModelError (order not supported by the data).
Estimate n4sid(const Eigen::VectorXd& y, const Eigen::VectorXd& u, int nk,
               const N4sidOptions& opt = {});

/// Transfer function of a SISO state-space model x+ = A x + B u, y = C x (D = 0):
/// returns {den, num} in z^-1 with den monic of degree n and num = [0, n1, ..., nn], i.e.
/// num(z^-1) has a leading zero for the one-sample delay of a strictly proper model.
std::pair<Poly, Poly> ss_to_tf(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                               const Eigen::RowVectorXd& C);

/// One row of an ARX order search (MATLAB arxstruc/selstruc).
struct OrderScore {
  Structure s;
  double loss = 0.0;  ///< V: mean squared one-step prediction error on the validation data
  double aic = 0.0;   ///< log(V (1 + 2 d / N)), d = na + nb, N = estimation samples
  double mdl = 0.0;   ///< V (1 + d log(N) / N)
};
enum class Criterion { kValidation, kAic, kMdl };
struct OrderRange {
  int na_min = 1, na_max = 4;
  int nb_min = 1, nb_max = 4;
  int nk_min = 1, nk_max = 3;
  void validate() const;
};
struct OrderSearch {
  std::vector<OrderScore> scores;
  Structure best;
  Criterion criterion = Criterion::kMdl;
};
/// Estimates every structure of `range` on (y, u), scores it on (yv, uv), picks the minimum
/// of `criterion`. The criteria are selstruc's; the default MDL guards against the small
/// validation gains of over-parameterised models.
OrderSearch arx_order_search(const Eigen::VectorXd& y, const Eigen::VectorXd& u,
                             const Eigen::VectorXd& yv, const Eigen::VectorXd& uv,
                             const OrderRange& range, Criterion criterion = Criterion::kMdl);

/// "aic" | "mdl" | "val" -> Criterion (ConfigError otherwise).
Criterion criterion_from_string(const std::string& s);

}  // namespace digitus::ident
