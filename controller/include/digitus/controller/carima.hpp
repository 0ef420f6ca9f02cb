#pragma once
// The CARIMA model of one finger (paper eq. 8; Clarke, Mohtadi & Tuffs 1987):
//   A(z^-1) y(t) = z^-nk B(z^-1) u(t) + C(z^-1) xi(t) / Delta,   Delta = 1 - z^-1.
// Delay convention (MATLAB's `arx`/`tf`): nk is the number of samples before b0 acts, so
// y(t) = ... + b0 u(t-nk) + b1 u(t-nk-1) + ...  The paper writes z^-d B u(t-1), i.e. nk = d + 1;
// its finger model (3 coefficients in A, 2 in B, one natural delay) is na = 2, nb = 2, nk = 1.
//
// Integrating plants (the finger is type 1, paper section 4.1.2): A and B are identified on
// the output increments Delta y; `integrating = true` records that, and position_a() restores
// the integrator, A_pos = A * Delta, for every use that works on positions (GPC, tuning).
#include <string>

#include <nlohmann/json.hpp>

#include "digitus/controller/poly.hpp"

namespace digitus::controller {

/// Bounds of a model (validate, the model file): a longer polynomial or delay is no finger
/// model but a broken file, and every buffer sized from them stays small.
inline constexpr int kMaxPolyLength = 32;
inline constexpr int kMaxDelay = 200;

struct CarimaModel {
  Poly a = Poly::Ones(1);  ///< A(z^-1), monic: a[0] == 1
  Poly b = Poly::Ones(1);  ///< B(z^-1) = b0 + b1 z^-1 + ...
  Poly c = Poly::Ones(1);  ///< C(z^-1) or T filter, monic; [1] is the paper's choice
  int nk = 1;              ///< input delay in samples (>= 1 for a sampled plant under ZOH)
  double ts = 0.01;        ///< sample time, seconds
  bool integrating = false;       ///< a, b describe Delta y (the integrator is restored below)
  std::string input_unit = "%";   ///< unit of u (duty percent)
  std::string output_unit = "deg";
  nlohmann::json source = nlohmann::json::object();  ///< provenance: method, fit, data file

  /// A of the position model: a * Delta when integrating, else a.
  [[nodiscard]] Poly position_a() const;
  /// Steady-state gain of B/A of the identified signal (per unit of u); infinite for A(1) = 0.
  [[nodiscard]] double dc_gain() const;
  /// Throws ModelError naming the field: empty or non-monic A/C, non-finite values,
  /// nk < 1, ts <= 0, B all zero, and, when require_stable, a pole of A on or outside |z| = 1
  /// (C must always be stable: it is inverted as a filter).
  void validate(bool require_stable = false) const;
};

/// Zero-order-hold discretisation of K / (s (tau s + 1)) (an integrator and a lag: a DC motor
/// driving an inertia, position output) at sample time ts, as an integrating CARIMA model:
/// A = 1 - p z^-1, B = K [ts - tau (1 - p), tau (1 - p) - p ts], nk = 1, p = exp(-ts / tau)
/// (e.g. Astrom & Wittenmark, Computer-Controlled Systems, table 2.1).
CarimaModel zoh_integrator_lag(double gain, double tau, double ts);

/// JSON model file, format "digitus.carima" version 1 (docs/model-file.md).
nlohmann::json to_json(const CarimaModel& m);
/// Parses and validates; `where` names the source (a file path) in error messages.
CarimaModel carima_from_json(const nlohmann::json& j, const std::string& where = "model");

/// Reads and validates a model file; throws FileError or ModelError with the path.
CarimaModel load_model(const std::string& path);
/// Writes a model file (pretty-printed JSON); throws FileError.
void save_model(const CarimaModel& m, const std::string& path);

}  // namespace digitus::controller
