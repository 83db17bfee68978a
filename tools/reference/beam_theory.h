// Closed-form beam theory for the cantilever references.
#pragma once

#include <cmath>

namespace mpstopo::reference {

struct BeamSection {
  double bending_modulus;  // E (plane stress) or E / (1 - nu^2) (plane strain)
  double shear_modulus;    // G
  double depth;            // H
  double thickness = 1;    // t
  double inertia() const { return thickness * depth * depth * depth / 12; }
  double area() const { return thickness * depth; }
};

// Tip deflection of a cantilever of length L under a tip force P (Timoshenko: bending plus
// shear with kappa = 5/6 for a rectangle).
inline double timoshenko_tip_deflection(const BeamSection& s, double length, double force) {
  const double kappa = 5.0 / 6.0;
  return force * length * length * length / (3 * s.bending_modulus * s.inertia()) +
         force * length / (kappa * s.shear_modulus * s.area());
}

// First bending frequency (rad/s) of a uniform Euler-Bernoulli cantilever:
// omega_1 = (beta_1 L)^2 sqrt(E I / (rho A L^4)), beta_1 L = 1.87510407 (root of
// cos(x) cosh(x) = -1).
inline double euler_bernoulli_first_frequency(const BeamSection& s, double density, double length) {
  // The root, by Newton's method on f(x) = cos x cosh x + 1 from 1.9.
  double x = 1.9;
  for (int k = 0; k < 50; ++k) {
    const double f = std::cos(x) * std::cosh(x) + 1;
    const double df = -std::sin(x) * std::cosh(x) + std::cos(x) * std::sinh(x);
    x -= f / df;
  }
  return x * x * std::sqrt(s.bending_modulus * s.inertia() / (density * s.area())) / (length * length);
}

}  // namespace mpstopo::reference
