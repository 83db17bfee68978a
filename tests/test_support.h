// Shared helpers of the tests: small bodies built in code, a fixed random generator.
#pragma once

#include <cstdint>
#include <random>

#include "engine/body.h"

namespace mpstopo::test {

inline Material steel_like(PlaneModel plane = PlaneModel::strain) {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  m.thickness = 1;
  m.plane = plane;
  return m;
}

// A rectangle of nx x ny particles with spacing l0, cells (0..nx-1, 0..ny-1).
template <class Real = double>
Body<Real> rectangle(int nx, int ny, double l0 = 0.01,
                     SurfaceCorrection correction = SurfaceCorrection::directional,
                     PlaneModel plane = PlaneModel::strain, double influence_radius = 2.0) {
  Body<Real> body(steel_like(plane), l0, influence_radius, correction);
  body.fill({{0, 0, nx * l0, ny * l0}});
  body.rebuild_bonds();
  return body;
}

// Fills the state with random displacements of relative size `strain` and rotations up to
// `angle`, from a fixed seed.
template <class Real>
void randomise_state(Body<Real>& body, double strain, double angle, std::uint32_t seed = 12345) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    p.ux[q] = Real(strain * body.spacing() * u(rng));
    p.uy[q] = Real(strain * body.spacing() * u(rng));
    p.theta[q] = Real(angle * u(rng));
  }
}

}  // namespace mpstopo::test
