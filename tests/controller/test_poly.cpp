#include <catch2/catch.hpp>

#include <cmath>

#include "digitus/controller/poly.hpp"

using namespace digitus::controller;

TEST_CASE("conv multiplies polynomials", "[poly]") {
  // (1 - 0.5 z^-1)(1 + 2 z^-1) = 1 + 1.5 z^-1 - z^-2
  Poly a(2), b(2);
  a << 1, -0.5;
  b << 1, 2;
  const Poly c = conv(a, b);
  REQUIRE(c.size() == 3);
  CHECK(c[0] == Approx(1));
  CHECK(c[1] == Approx(1.5));
  CHECK(c[2] == Approx(-1));
}

TEST_CASE("roots of A(z^-1) are the poles", "[poly]") {
  // (1 - 0.5 z^-1)(1 - 0.8 z^-1) has poles 0.5 and 0.8.
  Poly a(3);
  a << 1, -1.3, 0.4;
  auto r = roots(a);
  REQUIRE(r.size() == 2);
  double lo = std::min(r[0].real(), r[1].real()), hi = std::max(r[0].real(), r[1].real());
  CHECK(lo == Approx(0.5));
  CHECK(hi == Approx(0.8));
  CHECK(is_stable(a));
  Poly unstable(2);
  unstable << 1, -1.0;  // integrator: pole at z = 1 is not strictly stable
  CHECK_FALSE(is_stable(unstable));
}

TEST_CASE("simulate matches the difference equation written out", "[poly]") {
  Poly a(3), b(2);
  a << 1, -1.2, 0.35;
  b << 0.5, 0.25;
  Eigen::VectorXd u(6);
  u << 1, 0, -1, 2, 0, 0;
  const Eigen::VectorXd y = simulate(a, b, 2, u);
  // y(t) = 1.2 y(t-1) - 0.35 y(t-2) + 0.5 u(t-2) + 0.25 u(t-3)
  double y1 = 0, y2 = 0;
  for (int t = 0; t < 6; ++t) {
    const double ut2 = t >= 2 ? u[t - 2] : 0, ut3 = t >= 3 ? u[t - 3] : 0;
    const double yt = 1.2 * y1 - 0.35 * y2 + 0.5 * ut2 + 0.25 * ut3;
    CHECK(y[t] == Approx(yt).margin(1e-12));
    y2 = y1;
    y1 = yt;
  }
}

TEST_CASE("frequency response at w = 0 is the DC gain", "[poly]") {
  Poly a(2), b(1);
  a << 1, -0.9;
  b << 0.3;
  const auto g = freq_response(a, b, 1, 0.0);
  CHECK(g.real() == Approx(3.0));
  CHECK(g.imag() == Approx(0.0).margin(1e-12));
  // At w = pi: 0.3 e^{-j pi} / (1 + 0.9) = -0.3/1.9
  const auto gpi = freq_response(a, b, 1, M_PI);
  CHECK(gpi.real() == Approx(-0.3 / 1.9));
}
