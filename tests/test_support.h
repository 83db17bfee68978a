// Shared helpers of the tests: small bodies built in code, a fixed random generator.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/state_columns.h"
#include "kernels/bond_model_3d.h"

namespace mpstopo::test {

// The lattices of a test written once for both (doctest's TEST_CASE_TEMPLATE).
template <int D>
struct LatticeOf {
  static constexpr int dimension = D;
};
using Square = LatticeOf<2>;
using Cubic = LatticeOf<3>;

// The smallest complete scene file: a material, a lattice and a 10 x 5 domain, the rest defaults.
// Tests append the tables they are about.
inline const std::string minimal_scene = R"(
name = "t"
[material]
young_modulus = 1e9
poisson_ratio = 0.25
density = 1000
[lattice]
spacing = 0.1
[domain]
boxes = [[0, 0, 1, 0.5]]
)";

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
Body<Real, 2> rectangle(int nx, int ny, double l0 = 0.01,
                        SurfaceCorrection correction = SurfaceCorrection::directional,
                        PlaneModel plane = PlaneModel::strain, double influence_radius = 2.0) {
  Body<Real, 2> body(steel_like(plane), l0, influence_radius, correction);
  body.fill({{0, 0, nx * l0, ny * l0}});
  body.rebuild_bonds();
  return body;
}

// Fills the state with random displacements of relative size `strain` and rotations up to
// `angle` (on the cubic lattice rotation vectors, their quaternions filled), from a fixed seed,
// particle by particle in the order of the unknowns.
template <class Real, int Dimension>
void randomise_state(Body<Real, Dimension>& body, double strain, double angle, std::uint32_t seed = 12345) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto& p = body.particles;
  const auto state = state_columns(p);
  for (std::size_t q = 0; q < body.size(); ++q)
    for (std::size_t d = 0; d < state.size(); ++d)
      (*state[d])[q] = Real((d < std::size_t(Dimension) ? strain * body.spacing() : angle) * u(rng));
  if constexpr (Dimension == 3)
    for (std::size_t q = 0; q < body.size(); ++q) {
      const auto r = kernels::quaternion_of(double(p.tx[q]), double(p.ty[q]), double(p.tz[q]));
      p.qw[q] = Real(r.w), p.qx[q] = Real(r.x), p.qy[q] = Real(r.y), p.qz[q] = Real(r.z);
    }
}

}  // namespace mpstopo::test

namespace mpstopo::test {

// The cantilever of the engine issue: length L from x = 0, depth H, `depth_particles` through
// the depth, clamped by two fixed columns at x < 0, a total tip force on the last column.
struct Cantilever {
  Body<double, 2> body;
  std::vector<std::size_t> tip;  // the last column: loaded and probed
  double length, depth, spacing;
  double load_x() const { return length - 0.5 * spacing; }  // where the tip load acts
};

inline Cantilever cantilever(double length, double depth, int depth_particles, double force_y,
                             SurfaceCorrection correction = SurfaceCorrection::directional,
                             PlaneModel plane = PlaneModel::strain, double force_x = 0) {
  const double l0 = depth / depth_particles;
  Body<double, 2> body(steel_like(plane), l0, 2.0, correction);
  body.fill({{-2 * l0, 0, length, depth}});
  body.rebuild_bonds();
  std::vector<std::size_t> tip;
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (body.x0(p) < 0) body.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
    if (body.x0(p) > length - l0) tip.push_back(p);
  }
  for (std::size_t p : tip) {
    body.particles.load_x[p] = force_x / double(tip.size());
    body.particles.load_y[p] = force_y / double(tip.size());
  }
  return {std::move(body), tip, length, depth, l0};
}

inline std::array<double, 2> mean_displacement(const Body<double, 2>& body,
                                               const std::vector<std::size_t>& set) {
  double x = 0, y = 0;
  for (std::size_t p : set) x += body.particles.ux[p], y += body.particles.uy[p];
  return {x / double(set.size()), y / double(set.size())};
}

}  // namespace mpstopo::test
