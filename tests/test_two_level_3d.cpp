// The coarse matrix of the 3D two-level preconditioner (engine/solve/two_level_3d.h), found by
// probing with K v products, against T and K built here: T A_c^-1 T^T K T c must give T c back for
// any coarse vector c exactly when A_c = T^T K T. The body is uneven in size (aggregates cut by its
// faces), holed, clamped at one face and held in uy only beside it; aggregates of 3 cells take the
// 27-colour probing, of 4 and 5 the 8-colour one with its rows summed apart by face. Then the
// multilevel form, A_c inverted by a V-cycle: its first level against the same T^T K T assembled
// here, and conjugate gradients with it against the direct solve.
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "engine/model/tangent_3d.h"
#include "engine/solve/krylov.h"
#include "engine/solve/sparse_solver.h"
#include "engine/solve/two_level_3d.h"
#include "tests/test_support_3d.h"

using namespace mpstopo;

namespace {

constexpr double l0 = 0.01;

// 13 x 9 x 10 cells, less a hole of 3 x 3 cells through z; clamped at x = 0, held in uy beside it.
Body<double, 3> holed_block() {
  Body<double, 3> body(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  body.fill({0, 0, 0, 13 * l0, 9 * l0, 10 * l0}, [&](double x, double y, double) {
    return !(x > 5 * l0 && x < 8 * l0 && y > 3 * l0 && y < 6 * l0);
  });
  body.rebuild_bonds();
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (body.x0(q) < l0) p.flags[q] = ParticleFlags<3>::support;
    if (body.x0(q) > l0 && body.x0(q) < 2 * l0 && body.y0(q) < 3 * l0) p.flags[q] = 1u << 1;
  }
  return body;
}

void check_coarse_matrix(int block, std::size_t expected_aggregates) {
  Body<double, 3> body = holed_block();
  const auto& p = body.particles;
  const DofMap<3> dofs = DofMap<3>::of(p);
  const SparseTransposed k = assemble_tangent(body, Kinematics::small, dofs);  // symmetric here

  // T: each B^3 block of cells an aggregate, arms from its centroid in single precision (as the
  // preconditioner keeps them), a random translation and rotation each.
  std::map<std::array<int, 3>, std::array<double, 4>> centroid;  // sum x, y, z, count
  const auto key_of = [&](std::size_t q) {
    return std::array<int, 3>{p.i[q] / block, p.j[q] / block, p.k[q] / block};
  };
  for (std::size_t q = 0; q < body.size(); ++q) {
    auto& c = centroid[key_of(q)];
    c[0] += body.x0(q), c[1] += body.y0(q), c[2] += body.z0(q), c[3] += 1;
  }
  CHECK(centroid.size() == expected_aggregates);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::map<std::array<int, 3>, std::array<double, 6>> coarse;
  for (const auto& entry : centroid)
    coarse[entry.first] = {u(rng) * 1e-4, u(rng) * 1e-4, u(rng) * 1e-4,
                           u(rng) * 1e-3, u(rng) * 1e-3, u(rng) * 1e-3};
  Eigen::VectorXd tc = Eigen::VectorXd::Zero(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const auto& c = centroid[key_of(q)];
    const auto& m = coarse[key_of(q)];
    const double a[3] = {float(body.x0(q) - c[0] / c[3]), float(body.y0(q) - c[1] / c[3]),
                         float(body.z0(q) - c[2] / c[3])};
    const double mode[6] = {m[0] + m[4] * a[2] - m[5] * a[1],
                            m[1] + m[5] * a[0] - m[3] * a[2],
                            m[2] + m[3] * a[1] - m[4] * a[0],
                            m[3],
                            m[4],
                            m[5]};
    for (int d = 0; d < 6; ++d)
      if (const int e = dofs.at(q, d); e >= 0) tc[e] = mode[d];
  }

  TwoLevelPreconditioner3 pre;
  const LinearOperator product = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = k * v; };
  REQUIRE(pre.build(body, dofs, block, product));
  CHECK(pre.coarse_size() == 6 * centroid.size());  // no aggregate is held whole
  Eigen::VectorXd z = Eigen::VectorXd::Zero(dofs.count);
  pre.add_coarse_correction(k * tc, z);
  // The probes sum products over whole aggregates (round-off ~1e-14 of the entries), amplified by
  // the coarse solve's condition number; a wrong entry (a colouring clash, a row summed to the
  // wrong neighbour, a lost face) gives an error of order one.
  const double error = (z - tc).cwiseAbs().maxCoeff() / tc.cwiseAbs().maxCoeff();
  MESSAGE("aggregates of " << block << " cells: " << pre.coarse_size() << " coarse unknowns, relative error "
                           << error);
  CHECK(error < 1e-9);
}

}  // namespace

TEST_CASE("3D two-level coarse matrix equals T^T K T: aggregates of 3 cells and 27 colours") {
  check_coarse_matrix(3, 5 * 3 * 4);
}

TEST_CASE("3D two-level coarse matrix equals T^T K T: aggregates of 4 and 5 cells and 8 colours") {
  check_coarse_matrix(4, 4 * 3 * 3);
  check_coarse_matrix(5, 3 * 2 * 2);
}

TEST_CASE("3D multilevel coarse solve: A_c equals T^T K T and conjugate gradients find the direct answer") {
  Body<double, 3> body = holed_block();
  const auto& p = body.particles;
  const DofMap<3> dofs = DofMap<3>::of(p);
  const SparseTransposed k = assemble_tangent(body, Kinematics::small, dofs);
  const int block = 3;
  // T assembled: the aggregates numbered as the preconditioner numbers them (in the order of
  // their first particle), arms in single precision as it keeps them.
  std::map<std::array<int, 3>, int> number;
  std::vector<std::array<double, 4>> centroid;
  std::vector<int> aggregate(body.size());
  for (std::size_t q = 0; q < body.size(); ++q) {
    const std::array<int, 3> key{p.i[q] / block, p.j[q] / block, p.k[q] / block};
    const auto [it, inserted] = number.emplace(key, int(centroid.size()));
    if (inserted) centroid.push_back({0, 0, 0, 0});
    aggregate[q] = it->second;
    auto& c = centroid[std::size_t(it->second)];
    c[0] += body.x0(q), c[1] += body.y0(q), c[2] += body.z0(q), c[3] += 1;
  }
  const int coarse = int(6 * centroid.size());
  std::vector<Eigen::Triplet<double>> entries;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const auto& c = centroid[std::size_t(aggregate[q])];
    const double a[3] = {float(body.x0(q) - c[0] / c[3]), float(body.y0(q) - c[1] / c[3]),
                         float(body.z0(q) - c[2] / c[3])};
    // Row d of particle q, column 6 aggregate + mode: translations, then u = e x a, theta = e.
    double t[6][6] = {};
    for (int d = 0; d < 3; ++d) t[d][d] = 1, t[3 + d][3 + d] = 1;
    t[1][3] = -a[2], t[2][3] = a[1];  // rotation about x: u = e_x x a
    t[2][4] = -a[0], t[0][4] = a[2];  // about y
    t[0][5] = -a[1], t[1][5] = a[0];  // about z
    for (int d = 0; d < 6; ++d)
      if (const int e = dofs.at(q, d); e >= 0)
        for (int m = 0; m < 6; ++m)
          if (t[d][m] != 0) entries.emplace_back(e, 6 * aggregate[q] + m, t[d][m]);
  }
  Eigen::SparseMatrix<double> tm(dofs.count, coarse);
  tm.setFromTriplets(entries.begin(), entries.end());
  const Eigen::MatrixXd reference = Eigen::MatrixXd(tm.transpose() * (k * tm));

  const LinearOperator product = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = k * v; };
  TwoLevelPreconditioner3 exact, multilevel;
  REQUIRE(exact.build(body, dofs, block, product));
  CHECK(exact.coarse_levels() == 1);
  // Forced: every coarse matrix by the V-cycle, over nodes in blocks of 2 (5 x 3 x 4 nodes, then
  // 3 x 2 x 2 of 72 unknowns, factorised).
  HierarchySettings settings;
  settings.factor = 2;
  settings.coarsest_dofs = 100;
  REQUIRE(multilevel.build(body, dofs, block, product, 0, settings));
  REQUIRE(multilevel.coarse_levels() == 2);
  CHECK(multilevel.hierarchy().dofs(1) == 6 * 3 * 2 * 2);
  // The first level: T^T K T to the probes' round-off (the symmetrised probes).
  const Eigen::MatrixXd first = Eigen::MatrixXd(multilevel.hierarchy().matrix(0));
  REQUIRE(first.rows() == coarse);
  const double error = (first - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff();
  MESSAGE("multilevel A_c: " << coarse << " unknowns, relative error " << error);
  CHECK(error < 1e-12);

  // Conjugate gradients to 1e-10 under a load on the far face: the direct solve's answer with
  // either coarse solve, the V-cycle in at most 1.25 times the exact coarse solve's iterations
  // (measured 62 against 57; with a sign of the coarser level's rotation modes wrong, 74).
  Eigen::VectorXd load = Eigen::VectorXd::Zero(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q)
    if (body.x0(q) > 12 * l0)
      if (const int e = dofs.at(q, 1); e >= 0) load[e] = -1e3;
  SparseSolver direct;
  REQUIRE(direct.factor(k, true));
  Eigen::VectorXd reference_u;
  REQUIRE(direct.solve(load, reference_u));
  KrylovSettings ks;
  ks.relative_tolerance = 1e-10;
  ks.max_iterations = 1000;
  int iterations[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    const TwoLevelPreconditioner3& pre = pass == 0 ? exact : multilevel;
    const LinearOperator m = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { pre.apply(v, out); };
    Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs.count);
    const KrylovResult r = conjugate_gradients(product, m, load, u, ks);
    REQUIRE(r.converged);
    iterations[pass] = r.iterations;
    CHECK((u - reference_u).norm() < 1e-8 * reference_u.norm());
  }
  MESSAGE("conjugate gradients: " << iterations[0] << " iterations with A_c factorised, " << iterations[1]
                                  << " with the V-cycle");
  CHECK(iterations[1] <= 1.25 * iterations[0]);
}
