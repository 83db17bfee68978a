// The coarse matrix of the 3D two-level preconditioner (engine/solve/two_level_3d.h), found by
// probing with K v products, against T and K built here: T A_c^-1 T^T K T c must give T c back for
// any coarse vector c exactly when A_c = T^T K T. The body is uneven in size (aggregates cut by its
// faces), holed, clamped at one face and held in uy only beside it; aggregates of 3 cells take the
// 27-colour probing, of 4 and 5 the 8-colour one with its rows summed apart by face.
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "engine/model/tangent_3d.h"
#include "engine/solve/two_level_3d.h"
#include "tests/test_support_3d.h"

using namespace mpstopo;

namespace {

void check_coarse_matrix(int block, std::size_t expected_aggregates) {
  const double l0 = 0.01;
  Body3<double> body(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  // 13 x 9 x 10 cells, less a hole of 3 x 3 cells through z.
  body.fill({0, 0, 0, 13 * l0, 9 * l0, 10 * l0}, [&](double x, double y, double) {
    return !(x > 5 * l0 && x < 8 * l0 && y > 3 * l0 && y < 6 * l0);
  });
  body.rebuild_bonds();
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (body.x0(q) < l0) p.flags[q] = fixed_dof_3d;
    if (body.x0(q) > l0 && body.x0(q) < 2 * l0 && body.y0(q) < 3 * l0) p.flags[q] = 1u << 1;
  }
  const DofMap3 dofs = DofMap3::of(p);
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
