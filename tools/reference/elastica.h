// The elastica of a cantilever under a dead tip load (large deflection, inextensible
// Euler-Bernoulli beam), by shooting: with theta(s) the slope and alpha = P L^2 / (E I),
//   theta'' = (alpha / L^2) cos(theta),  theta(0) = 0,  theta'(L) = 0,
// for a downward load P at the free end; x' = cos(theta), y' = sin(theta).
// Checked in the tests against the classical table (Bisshopp & Drucker 1945): alpha = 1 gives
// a vertical tip deflection of 0.3017 L and a horizontal one of 0.0564 L.
#pragma once

#include <array>
#include <cmath>

namespace mpstopo::reference {

struct ElasticaTip {
  double horizontal;  // x(L) - L (negative: the tip moves towards the clamp), per L
  double vertical;    // y(L) (negative: down), per L
};

namespace detail {
// Integrates from s = 0 with theta'(0) = k0 (unit length); returns theta'(1) and the tip.
inline std::array<double, 3> shoot(double alpha, double k0, int steps) {
  double theta = 0, kappa = k0, x = 0, y = 0;
  const double h = 1.0 / steps;
  const auto rhs = [alpha](const std::array<double, 4>& s) {
    return std::array<double, 4>{s[1], alpha * std::cos(s[0]), std::cos(s[0]), std::sin(s[0])};
  };
  for (int k = 0; k < steps; ++k) {
    const std::array<double, 4> s0{theta, kappa, x, y};
    const auto k1 = rhs(s0);
    std::array<double, 4> s1, s2, s3;
    for (int c = 0; c < 4; ++c) s1[c] = s0[c] + 0.5 * h * k1[c];
    const auto k2 = rhs(s1);
    for (int c = 0; c < 4; ++c) s2[c] = s0[c] + 0.5 * h * k2[c];
    const auto k3 = rhs(s2);
    for (int c = 0; c < 4; ++c) s3[c] = s0[c] + h * k3[c];
    const auto k4 = rhs(s3);
    theta += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
    kappa += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
    x += h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]);
    y += h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]);
  }
  return {kappa, x, y};
}
}  // namespace detail

// Tip displacement per unit length for alpha = P L^2 / (E I) > 0.
inline ElasticaTip elastica_tip(double alpha, int steps = 4000) {
  // theta'(0) lies in [-alpha, 0]: bisection on theta'(1) = 0.
  double lo = -alpha, hi = 0;
  for (int k = 0; k < 80; ++k) {
    const double mid = 0.5 * (lo + hi);
    (detail::shoot(alpha, mid, steps)[0] > 0 ? hi : lo) = mid;
  }
  const auto end = detail::shoot(alpha, 0.5 * (lo + hi), steps);
  return {end[1] - 1, end[2]};
}

}  // namespace mpstopo::reference
