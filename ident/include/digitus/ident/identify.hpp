#pragma once
// The method comparison a user runs on their own finger (paper Table 1): preprocess, estimate
// with ARX (optionally order search), OE, PEM, N4SID (and IV), evaluate on identification and
// validation data, pick a model, and turn it into the CARIMA model the GPC loads.
// One code path for digitus-ident and for the simulated-hand experiment of digitus-sim.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "digitus/controller/carima.hpp"
#include "digitus/ident/dataset.hpp"
#include "digitus/ident/evaluate.hpp"
#include "digitus/ident/methods.hpp"

namespace digitus::ident {

/// Options of identify_all (defaults: the paper's structure na = 2, nb = 2, nk = 1).
struct Options {
  std::vector<std::string> methods = {"arx", "oe", "pem", "n4sid"};  ///< any of arx iv oe pem bj n4sid
  Structure structure;         ///< used unless `search`
  bool search = false;         ///< ARX order search over `range` (the result is used by all methods)
  OrderRange range;
  Criterion criterion = Criterion::kMdl;
  bool integrating = false;    ///< identify on increments, report position fits too
  bool detrend = true;         ///< remove the means of u and y (of increments when integrating)
  double lowpass_hz = 0.0;     ///< > 0: zero-phase low-pass of u and y before estimation
  int nc = 1;                  ///< PEM: order of C in ARMAX; BJ: order of C
  int nd = 1;                  ///< BJ: order of D
  int n4sid_order = 0;         ///< 0: na (the same number of poles as the other methods);
                               ///< -1: from the singular values; > 0: given
  int n4sid_horizon = 0;       ///< block rows; 0: automatic (N4sidOptions::horizon)
  SubspaceWeighting n4sid_weighting = SubspaceWeighting::kMoesp;
  bool n4sid_feedthrough = false;  ///< N4SID estimates D: its model's nk is structure.nk - 1
  bool x0_estimate = false;    ///< also report fits from an estimated initial state
  int max_lag = 25;            ///< residual tests
  std::string select = "best";  ///< "best" (highest fit_val; fit_val_position when integrating) or a method name
  std::string input_unit = "%";
  std::string output_unit = "deg";
  void validate() const;       ///< ConfigError naming the field
};

/// One row of the comparison.
struct MethodReport {
  std::string method;
  Estimate estimate;
  double fit_id = 0.0;             ///< % on the identified signal (increments when integrating)
  double fit_val = 0.0;
  double fit_val_one_step = 0.0;   ///< one-step-ahead fit on validation data
  double fit_id_x0 = 0.0;          ///< x0_estimate: fits from the best initial state
  double fit_val_x0 = 0.0;
  double fit_id_position = 0.0;    ///< integrating only
  double fit_val_position = 0.0;   ///< integrating only
  std::vector<std::complex<double>> poles, zeros;
  double dc_gain = 0.0;
  ResidualAnalysis residuals;      ///< of the one-step prediction error on validation data
  Eigen::VectorXd sim_val;         ///< simulated validation output (identified signal)
  Eigen::VectorXd sim_val_position;///< integrating only
};

/// Everything identify_all found.
struct Report {
  Options options;
  std::vector<MethodReport> models;
  std::size_t selected = 0;        ///< index into models
  bool has_search = false;
  OrderSearch search;
  double ts = 0.0;
  std::string id_name, val_name;
  Eigen::VectorXd y_val;           ///< validation signal identified (after preprocessing)
  Eigen::VectorXd y_val_position;  ///< integrating only: measured validation position
  /// The CARIMA model of the selected row (integrating flag, units, source metadata set).
  [[nodiscard]] controller::CarimaModel model() const;
  /// The CARIMA model of row i (ModelError for a model with nk = 0: the GPC needs nk >= 1).
  [[nodiscard]] controller::CarimaModel model(std::size_t i) const;
};

/// Runs the comparison. id and val are raw logs (position when integrating); throws
/// ConfigError / DataError / ModelError.
Report identify_all(const Dataset& id, const Dataset& val, const Options& opt);

/// {"models": [{method, A, B, C, nk, fit_id, fit_val, fit_val_one_step, fit_val_position?,
///  poles, zeros, dc_gain, residual_whiteness_ok, ...}], "selected", "order_search"?, ...}
nlohmann::json to_json(const Report& r);

/// The Table-1 analogue as fixed-width text.
std::string table(const Report& r);

}  // namespace digitus::ident
