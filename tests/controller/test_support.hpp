#pragma once
// Helpers shared by the controller tests: seeded random models and a plain plant simulator
// written independently of the controller (position form of the difference equation).
#include <random>
#include <vector>

#include "digitus/controller/carima.hpp"

namespace digitus::testing {

/// Random CARIMA model: stable increment dynamics with real or complex poles in |z| < 0.9,
/// random B, nk in 1..2, integrating or not, optional T filter.
inline controller::CarimaModel random_model(std::mt19937& rng, bool integrating, bool t_filter) {
  using controller::Poly;
  std::uniform_real_distribution<double> r(0.1, 0.85), ph(0.1, 1.2), bb(-1.0, 1.0);
  std::uniform_int_distribution<int> order(1, 2), nk(1, 2), coin(0, 1);
  controller::CarimaModel m;
  const int na = order(rng);
  if (na == 1) {
    m.a = (Poly(2) << 1.0, -r(rng)).finished();
  } else if (coin(rng)) {  // complex pair r e^{+-j phi}
    const double rad = r(rng), phi = ph(rng);
    m.a = (Poly(3) << 1.0, -2 * rad * std::cos(phi), rad * rad).finished();
  } else {
    const double p1 = r(rng), p2 = -r(rng) * 0.5;
    m.a = (Poly(3) << 1.0, -(p1 + p2), p1 * p2).finished();
  }
  const int nb = order(rng);
  m.b = Poly(nb);
  for (int i = 0; i < nb; ++i) m.b[i] = bb(rng);
  m.b[0] += m.b[0] >= 0 ? 0.2 : -0.2;  // keep B away from zero
  m.nk = nk(rng);
  m.ts = 0.01;
  m.integrating = integrating;
  if (t_filter) m.c = (Poly(2) << 1.0, -0.8).finished();
  return m;
}

/// y(t) of A_pos y = B u(t - nk) for the whole history, written out sample by sample.
struct PositionSim {
  controller::Poly a, b;
  int nk;
  std::vector<double> u, y;
  explicit PositionSim(const controller::CarimaModel& m) : a(m.position_a()), b(m.b), nk(m.nk) {}
  /// Output at time index t = y.size() given inputs u[0..]; appends and returns it.
  double output_now(double disturbance = 0.0) {
    const long t = static_cast<long>(y.size());
    double v = 0;
    for (long j = 0; j < b.size(); ++j) {
      const long k = t - nk - j;
      if (k >= 0 && k < static_cast<long>(u.size())) v += b[j] * u[static_cast<std::size_t>(k)];
    }
    for (long i = 1; i < a.size(); ++i) {
      if (t - i >= 0) v -= a[i] * y[static_cast<std::size_t>(t - i)];
    }
    y.push_back(v + disturbance);
    return y.back();
  }
};

}  // namespace digitus::testing
