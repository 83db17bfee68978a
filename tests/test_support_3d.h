// Shared helpers of the 3D tests: blocks of the cubic lattice built in code, random states.
#pragma once

#include <cstdint>
#include <random>

#include "engine/model/body_3d.h"
#include "tests/test_support.h"

namespace mpstopo::test {

// A block of nx x ny x nz particles with spacing l0, cells (0..nx-1, 0..ny-1, 0..nz-1).
template <class Real = double>
Body3<Real> block(int nx, int ny, int nz, double l0 = 0.01,
                  SurfaceCorrection correction = SurfaceCorrection::directional) {
  Body3<Real> body(steel_like(), l0, 2.0, correction);
  body.fill({0, 0, 0, nx * l0, ny * l0, nz * l0});
  body.rebuild_bonds();
  return body;
}

// Random displacements of relative size `strain` and rotation vectors of components up to `angle`,
// with the quaternions of the rotations filled, from a fixed seed.
template <class Real>
void randomise_state(Body3<Real>& body, double strain, double angle, std::uint32_t seed = 12345) {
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
