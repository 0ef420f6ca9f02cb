#pragma once
// Polynomials in the delay operator z^-1, stored as coefficient vectors p = [p0, p1, ..., pn]
// meaning p0 + p1 z^-1 + ... + pn z^-n. Design-time helpers: they may allocate.
#include <complex>
#include <vector>

#include <Eigen/Dense>

namespace digitus::controller {

using Poly = Eigen::VectorXd;

/// Product of two polynomials in z^-1 (discrete convolution of the coefficients).
Poly conv(const Poly& a, const Poly& b);

/// The differencing operator Delta = 1 - z^-1.
Poly delta();

/// Roots in z of p0 z^n + p1 z^(n-1) + ... + pn (the poles when p is A(z^-1)), from the
/// eigenvalues of the companion matrix. Trailing zero coefficients give no roots (z^-k factors).
std::vector<std::complex<double>> roots(const Poly& p);

/// True when every root of p lies strictly inside the circle of radius `radius`.
bool is_stable(const Poly& p, double radius = 1.0);

/// p(z^-1) evaluated at z = e^{j w}, w in radians per sample.
std::complex<double> eval_unit_circle(const Poly& p, double w);

/// Frequency response of z^-nk B(z^-1)/A(z^-1) at w rad/sample.
std::complex<double> freq_response(const Poly& a, const Poly& b, int nk, double w);

/// Simulates A(z^-1) y(t) = B(z^-1) u(t - nk) from rest; returns y with the length of u.
Eigen::VectorXd simulate(const Poly& a, const Poly& b, int nk, const Eigen::VectorXd& u);

/// First n samples (t = 0..n-1) of the response of z^-nk B/A to a unit step applied at t = 0.
Eigen::VectorXd step_response(const Poly& a, const Poly& b, int nk, int n);

}  // namespace digitus::controller
