// Shared helpers of the 3D tests: blocks of the cubic lattice built in code, random states.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "engine/model/body.h"
#include "kernels/bond_model_3d.h"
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

// Random displacements of relative size `strain` and rotation vectors of components up to `angle`,
// with the quaternions of the rotations filled, from a fixed seed.
template <class Real>
void randomise_state(Body<Real, 3>& body, double strain, double angle, std::uint32_t seed = 12345) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    p.ux[q] = Real(strain * body.spacing() * u(rng));
    p.uy[q] = Real(strain * body.spacing() * u(rng));
    p.uz[q] = Real(strain * body.spacing() * u(rng));
    p.tx[q] = Real(angle * u(rng));
    p.ty[q] = Real(angle * u(rng));
    p.tz[q] = Real(angle * u(rng));
  }
  for (std::size_t q = 0; q < body.size(); ++q) {
    const auto r = kernels::quaternion_of(double(p.tx[q]), double(p.ty[q]), double(p.tz[q]));
    p.qw[q] = Real(r.w), p.qx[q] = Real(r.x), p.qy[q] = Real(r.y), p.qz[q] = Real(r.z);
  }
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
