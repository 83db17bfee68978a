// Shared helpers of the 3D tests: blocks and cantilevers of the cubic lattice built in code (the
// random states of both lattices are in tests/test_support.h).
#pragma once

#include <array>
#include <vector>

#include "engine/model/body.h"
#include "tests/test_support.h"

namespace mpstopo::test {

// A block of nx x ny x nz particles with spacing l0, cells (0..nx-1, 0..ny-1, 0..nz-1).
template <class Real = double>
Body<Real, 3> block(int nx, int ny, int nz, double l0 = 0.01,
                    SurfaceCorrection correction = SurfaceCorrection::directional) {
  Body<Real, 3> body(steel_like(), l0, 2.0, correction);
  body.fill({0, 0, 0, nx * l0, ny * l0, nz * l0});
  body.rebuild_bonds();
  return body;
}

}  // namespace mpstopo::test

namespace mpstopo::test {

// A square-section cantilever on the cubic lattice: the 2D test::cantilever with a depth of
// particles in z too. Two layers at x < 0 are held (all six unknowns); the force is shared by the
// last layer, at x_c = L - l0/2.
struct Cantilever3 {
  Body<double, 3> body;
  std::vector<std::size_t> tip;
  double length, depth, l0;
};

inline Cantilever3 cantilever3(double length, double depth, int depth_particles,
                               const std::array<double, 3>& force,
                               SurfaceCorrection correction = SurfaceCorrection::directional) {
  const double l0 = depth / depth_particles;
  Body<double, 3> body(steel_like(), l0, 2.0, correction);
  body.fill({-2 * l0, 0, 0, length, depth, depth});
  body.rebuild_bonds();
  std::vector<std::size_t> tip;
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (body.x0(p) < 0) body.particles.flags[p] = ParticleFlags<3>::support;
    if (body.x0(p) > length - l0) tip.push_back(p);
  }
  for (std::size_t p : tip) {
    body.particles.load_x[p] = force[0] / double(tip.size());
    body.particles.load_y[p] = force[1] / double(tip.size());
    body.particles.load_z[p] = force[2] / double(tip.size());
  }
  return {std::move(body), tip, length, depth, l0};
}

}  // namespace mpstopo::test
