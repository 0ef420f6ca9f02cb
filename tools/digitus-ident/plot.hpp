#pragma once
// PNG plots of an identification report via gnuplot (data file + script, then `gnuplot`).
#include <string>

#include "digitus/ident/identify.hpp"

namespace digitus::tools {

/// Writes DIR/validation.{dat,gp,png} (measured vs simulated validation output, every method;
/// positions too when integrating) and DIR/residuals.{dat,gp,png} (residual autocorrelation of
/// every method with the 99 % bound). Throws FileError if DIR cannot be written or gnuplot is
/// missing or fails.
void plot_report(const ident::Report& r, const std::string& dir);

}  // namespace digitus::tools
