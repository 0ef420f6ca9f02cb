// Links digitus::controller from the installed package and checks one figure against a hand
// computation: w = 0, 1, 2, 3 against y = 0 at Ts = 0.5 s gives IAE = (0+1+2+3) * 0.5 = 3 and
// RMSE = sqrt((0+1+4+9) / 4) = sqrt(3.5).
#include <cmath>
#include <cstdio>

#include "digitus/controller/metrics.hpp"

int main() {
  const auto m = digitus::controller::compute_metrics({0, 1, 2, 3}, {0, 0, 0, 0}, {0, 0, 0, 0},
                                                      0.5, 0.0);
  const bool ok = std::abs(m.iae - 3.0) < 1e-12 && std::abs(m.rmse - std::sqrt(3.5)) < 1e-12;
  std::printf("consumer: iae %.6f (3), rmse %.6f (%.6f): %s\n", m.iae, m.rmse, std::sqrt(3.5),
              ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
