// Supports and loads on either lattice: the conditions' calls (engine/model/conditions.h), and
// the supports' check (engine/model/support_check.h) against an independent criterion: a body's
// pieces are all held exactly when its small-kinematics stiffness on the free dofs is regular,
// since that stiffness's null space is the rigid motions the supports leave free.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <random>
#include <string>

#include "engine/model/cell_neighbours.h"
#include "engine/model/conditions.h"
#include "engine/model/probe.h"
#include "engine/model/support_check.h"
#include "engine/model/tangent.h"
#include "engine/solve/static_solver.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

using test::Cubic;
using test::Square;

constexpr double l0 = 0.01;

// A block of nx x ny (x nz) cells from cell `first_i` along x.
template <int D>
void add_block(Body<double, D>& body, int first_i, int nx, int ny, int nz) {
  if constexpr (D == 3)
    body.fill({first_i * l0, 0, 0, (first_i + nx) * l0, ny * l0, nz * l0});
  else
    body.fill({{first_i * l0, 0, (first_i + nx) * l0, ny * l0}});
}

template <int D>
Body<double, D> block(int nx, int ny, int nz) {
  Body<double, D> body(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  add_block(body, 0, nx, ny, nz);
  body.rebuild_bonds();
  return body;
}

// The face of the block at x < l0 (the first column of cells).
template <int D>
Box<D> first_face() {
  if constexpr (D == 3)
    return {0, 0, 0, l0, 1, 1};
  else
    return {0, 0, l0, 1};
}

// Whether the small-kinematics stiffness on the free dofs is regular: its smallest eigenvalue above
// 1e-9 of its largest (rigid motions give zeros to rounding, the softest deformation of these
// blocks is far above 1e-9).
template <int D>
bool stiffness_regular(const Body<double, D>& body) {
  const auto dofs = DofMap<D>::of(body.particles);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_tangent(body, Kinematics::small, dofs));
  const Eigen::VectorXd eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (k + k.transpose())).eigenvalues();
  return eigenvalues.minCoeff() > 1e-9 * eigenvalues.maxCoeff();
}

}  // namespace

TEST_CASE_TEMPLATE("supports' check: held exactly when the stiffness on the free dofs is regular", L, Square,
                   Cubic) {
  constexpr int D = L::dimension;
  constexpr int dofs = ParticleFlags<D>::dofs;
  // Random sets of held (particle, unknown) pairs on a block, from one to three times as many as a
  // particle has unknowns: many leave a rigid motion free, some hold the block, and every verdict
  // must be the stiffness's.
  std::mt19937 rng(2026);
  const Body<double, D> free = block<D>(4, 3, 3);
  int held = 0, loose = 0;
  for (int trial = 0; trial < 80; ++trial) {
    Body<double, D> body = free;
    const int count = 1 + int(rng() % unsigned(3 * dofs));
    for (int n = 0; n < count; ++n) {
      const std::size_t p = rng() % body.size();
      body.particles.flags[p] |= ParticleFlags<D>::fixed(int(rng() % unsigned(dofs)));
    }
    const bool regular = stiffness_regular(body);
    const std::string why = unsupported_piece(body);
    CHECK_MESSAGE(why.empty() == regular, "trial " << trial << ": " << why);
    (regular ? held : loose) += 1;
  }
  // Both verdicts were met, so the comparison could fail either way.
  MESSAGE(held << " of 80 held");
  CHECK(held >= 10);
  CHECK(loose >= 10);
}

TEST_CASE_TEMPLATE("supports' check: a pin, a clamped face, a second piece held by nothing", L, Square,
                   Cubic) {
  constexpr int D = L::dimension;
  Body<double, D> body = block<D>(6, 3, 3);
  // One particle held in its displacement: the block turns about it.
  body.particles.flags[0] |= std::uint8_t(displacement_only<D>);
  CHECK(!unsupported_piece(body).empty());
  // The whole first face held in its displacement: nothing moves rigidly.
  fix(body, first_face<D>(), displacement_only<D>);
  CHECK(unsupported_piece(body).empty());

  // A second block three cells beyond the first (no bond spans the gap of 3 l0 > re = 2 l0), held
  // by nothing: the message names it by its size and a cell, and the static solve refuses it.
  Body<double, D> two(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  add_block(two, 0, 6, 3, 3);
  add_block(two, 9, 2, 3, 3);
  two.rebuild_bonds();
  fix(two, first_face<D>());
  const std::string why = unsupported_piece(two);
  const int second = D == 3 ? 2 * 3 * 3 : 2 * 3;
  CHECK(why.find("piece of " + std::to_string(second) + " particles") != std::string::npos);
  CHECK(why.find("cell (9, 0") != std::string::npos);
  StaticSettings s;
  s.kinematics = Kinematics::small;
  const StaticResult r = solve_static(two, s);
  CHECK(!r.converged);
  CHECK(r.failure == why);
}

TEST_CASE_TEMPLATE("cell neighbours: the bond table's pairs read from the cells, and the check without bonds",
                   L, Square, Cubic) {
  constexpr int D = L::dimension;
  // A block with a random third of its cells removed (holes, loose particles, several pieces), at
  // an influence radius whose stencil reaches two cells along the axes (2.1 l0).
  std::mt19937 rng(30);
  Body<double, D> body(test::steel_like(), l0, 2.1, SurfaceCorrection::directional);
  add_block(body, 0, 7, 5, 4);
  std::vector<bool> keep(body.size());
  for (std::size_t p = 0; p < body.size(); ++p) keep[p] = rng() % 3 != 0;
  body.particles.compact(keep);
  body.rebuild_bonds();
  const CellNeighbours<Body<double, D>> neighbours(body);
  for (std::size_t p = 0; p < body.size(); ++p) {
    std::vector<std::size_t> from_cells, from_bonds;
    neighbours.for_each(p, [&](std::size_t q) { from_cells.push_back(q); });
    for (int k = 0; k < body.bonds.slots; ++k)
      if (body.bonds.has(k, p)) from_bonds.push_back(std::size_t(body.bonds.at(k, p)));
    REQUIRE_MESSAGE(from_cells == from_bonds, "particle " << p);
  }
  CHECK(neighbours.bond_count() == body.bonds.count());
  CHECK(body.bonds.count() > body.size());  // most particles kept bonds: the comparison had pairs

  // The supports' check reads the pairs from the cells: a body with no bond table gets the same
  // verdict, and names the same piece. Unheld, and with the first face clamped; then with a
  // second block beyond the reach of any bond, held by nothing.
  Body<double, D> no_bonds(test::steel_like(), l0, 2.1, SurfaceCorrection::directional);
  no_bonds.particles = body.particles;
  CHECK(!unsupported_piece(body).empty());
  CHECK(unsupported_piece(no_bonds) == unsupported_piece(body));
  fix(body, first_face<D>());
  fix(no_bonds, first_face<D>());
  CHECK(unsupported_piece(no_bonds) == unsupported_piece(body));
  add_block(body, 12, 2, 3, 3);
  body.rebuild_bonds();
  fix(body, first_face<D>());
  no_bonds.particles = body.particles;
  const std::string why = unsupported_piece(body);
  CHECK(why.find("cell (12, 0") != std::string::npos);
  CHECK(unsupported_piece(no_bonds) == why);
}

TEST_CASE_TEMPLATE("conditions on either lattice: fix by mask, a force shared, cleared but frozen kept", L,
                   Square, Cubic) {
  constexpr int D = L::dimension;
  using Flags = ParticleFlags<D>;
  Body<double, D> body = block<D>(5, 3, 3);
  const Box<D> face = first_face<D>();
  const std::size_t face_count = D == 3 ? 9 : 3;
  // The displacement held, the rotation free, on the face's particles and no other.
  CHECK(fix(body, face, displacement_only<D>) == face_count);
  std::size_t held = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const bool on_face = body.x0(q) < l0;
    held += on_face;
    for (int d = 0; d < Flags::dofs; ++d) CHECK(body.particles.is_fixed(q, d) == (on_face && d < D));
  }
  CHECK(held == face_count);
  // A force on the last column, shared equally: the loads add up to it, each particle loaded.
  Box<D> tip = face;
  tip.xmin = 4 * l0, tip.xmax = 5 * l0;
  Vector<D> force{};
  force[1] = -300;
  force[D - 1] += 90;  // x of nothing in 2D: y again; z in 3D
  const auto tip_particles = particles_in(body, tip);
  CHECK(apply_force(body, tip, force) == tip_particles.size());
  Vector<D> total{};
  for (const std::size_t q : tip_particles) {
    total[0] += body.particles.load_x[q], total[1] += body.particles.load_y[q];
    if constexpr (D == 3) total[2] += body.particles.load_z[q];
    CHECK((body.particles.flags[q] & Flags::loaded) != 0);
  }
  for (int d = 0; d < D; ++d)
    CHECK(total[std::size_t(d)] == doctest::Approx(force[std::size_t(d)]).epsilon(1e-12));
  // A probe of a displaced tip reads the mean of its particles' displacements.
  for (std::size_t k = 0; k < tip_particles.size(); ++k)
    body.particles.uy[tip_particles[k]] = -0.001 * double(k + 1);
  const double mean_uy = -0.001 * double(tip_particles.size() + 1) / 2;
  CHECK(probe_displacement(body, {"tip", tip_particles})[1] == doctest::Approx(mean_uy).epsilon(1e-12));
  // Clearing takes supports and loads away and keeps what the optimiser froze.
  body.particles.flags[0] |= Flags::frozen;
  clear_conditions(body);
  for (std::size_t q = 0; q < body.size(); ++q) {
    CHECK(body.particles.flags[q] == (q == 0 ? Flags::frozen : 0));
    CHECK(body.particles.load_y[q] == 0);
  }
}
