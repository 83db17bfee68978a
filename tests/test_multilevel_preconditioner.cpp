// The two-level preconditioner's parts are found by probing the force kernel, not from an assembled
// K; here both are held against the assembled linear stiffness (engine/model/tangent.h).
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <random>

#include "engine/optimize/topology_change.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/multilevel_preconditioner.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

// The dense linear stiffness K over the free dofs (K is symmetric for small kinematics).
Eigen::MatrixXd dense_stiffness(const Body<double, 2>& body, const DofMap<2>& dofs) {
  return Eigen::MatrixXd(assemble_tangent(body, Kinematics::small, dofs)).transpose();
}

}  // namespace

TEST_CASE("probed diagonal blocks invert the assembled stiffness's blocks") {
  test::Cantilever beam = test::cantilever(0.18, 0.06, 6, -1e5);
  const DofMap<2> dofs = DofMap<2>::of(beam.body.particles);
  const Eigen::MatrixXd k = dense_stiffness(beam.body, dofs);
  ForceOperator<double, 2> work(beam.body);
  const std::vector<float> inverse = inverted_diagonal_blocks(work, Kinematics::small, dofs);
  double worst = 0;
  int checked = 0;
  for (std::size_t q = 0; q < beam.body.size(); ++q) {
    if (dofs.at(q, 0) < 0 || dofs.at(q, 1) < 0 || dofs.at(q, 2) < 0) continue;  // clamped
    Eigen::Matrix3d block;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) block(r, c) = k(dofs.at(q, r), dofs.at(q, c));
    const Eigen::Matrix3d product =
        Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(&inverse[9 * q]).cast<double>() * block;
    worst = std::max(worst, (product - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
    ++checked;
  }
  CHECK(checked > 50);
  // The inverse is stored in single precision (6e-8) and a block's condition number, with its
  // torque row in N m against forces in N, is ~1e2 here: 1e-4 leaves a margin of ten.
  CHECK(worst < 1e-4);
}

namespace {

// A beam 40 x 12 cells with a slot one cell wide (i = 9, j = 1 .. 7) that splits the 4 x 4 block
// (8..11, 4..7) into two parts joined only outside it, and a block (20..23, 4..7) emptied but for
// two 2 x 2 squares that meet at a corner: two parts again.
test::Cantilever beam_with_holes() {
  test::Cantilever beam = test::cantilever(0.4, 0.12, 12, -1e5);
  std::vector<bool> keep(beam.body.size(), true);
  for (std::size_t q = 0; q < beam.body.size(); ++q) {
    const int i = beam.body.particles.i[q], j = beam.body.particles.j[q];
    if (i == 9 && j >= 1 && j <= 7) keep[q] = false;
    if ((i == 20 || i == 21) && (j == 6 || j == 7)) keep[q] = false;
    if ((i == 22 || i == 23) && (j == 4 || j == 5)) keep[q] = false;
  }
  change_topology(beam.body, keep, {});
  beam.tip.clear();
  for (std::size_t q = 0; q < beam.body.size(); ++q)
    if (beam.body.particles.load_y[q] != 0) beam.tip.push_back(q);
  return beam;
}

// M^-1 r = D^-1 r + P A_c^-1 P^T r with A_c = P^T K P, so for r = K P c the coarse part returns P c
// exactly, symmetric K or not. P is built here from its definition (rigid modes of the parts of
// 4 x 4 cell blocks joined through faces, found by a flood fill of each block), and the products
// come from the assembled K, independently of the force kernel.
void check_coarse_correction(Kinematics kinematics, bool holes, std::size_t expected_aggregates) {
  test::Cantilever beam = holes ? beam_with_holes() : test::cantilever(0.3, 0.06, 6, -1e5);
  Body<double, 2>& body = beam.body;
  if (kinematics == Kinematics::finite) test::randomise_state(body, 0.02, 0.4);  // far from the reference
  const DofMap<2> dofs = DofMap<2>::of(body.particles);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_tangent(body, kinematics, dofs)).transpose();

  // The tangent's rigid modes turn about the deformed positions.
  const bool deformed = kinematics == Kinematics::finite;
  const auto x = [&](std::size_t q) { return body.x0(q) + (deformed ? body.particles.ux[q] : 0.0); };
  const auto y = [&](std::size_t q) { return body.y0(q) + (deformed ? body.particles.uy[q] : 0.0); };
  constexpr int block = 4;
  const auto floor_div = [](int a) { return a >= 0 ? a / block : -((-a + block - 1) / block); };
  // Each particle's aggregate: its block and the first particle of its part.
  const auto& pp = body.particles;
  std::vector<std::array<int, 3>> key_of(body.size(), {0, 0, -1});
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (key_of[q][2] >= 0) continue;
    const int bi = floor_div(pp.i[q]), bj = floor_div(pp.j[q]);
    std::vector<std::size_t> stack{q};
    key_of[q] = {bi, bj, int(q)};
    while (!stack.empty()) {
      const std::size_t a = stack.back();
      stack.pop_back();
      for (const auto& f : {std::array<int, 2>{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const std::int32_t b = body.index.find(pp.i[a] + f[0], pp.j[a] + f[1]);
        if (b < 0 || key_of[std::size_t(b)][2] >= 0) continue;
        if (floor_div(pp.i[std::size_t(b)]) != bi || floor_div(pp.j[std::size_t(b)]) != bj) continue;
        key_of[std::size_t(b)] = {bi, bj, int(q)};
        stack.push_back(std::size_t(b));
      }
    }
  }
  std::map<std::array<int, 3>, std::array<double, 3>> centroid;  // sum x, sum y, count
  for (std::size_t q = 0; q < body.size(); ++q) {
    auto& c = centroid[key_of[q]];
    c[0] += x(q), c[1] += y(q), c[2] += 1;
  }
  CHECK(centroid.size() == expected_aggregates);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::map<std::array<int, 3>, std::array<double, 3>> coarse;  // random modes per aggregate
  for (const auto& [key, c] : centroid) coarse[key] = {u(rng) * 1e-4, u(rng) * 1e-4, u(rng) * 1e-3};
  Eigen::VectorXd pc = Eigen::VectorXd::Zero(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const std::array<int, 3>& key = key_of[q];
    const auto& c = centroid[key];
    const auto& m = coarse[key];
    // The preconditioner keeps the arms in single precision; so does the reference.
    const double ax = float(x(q) - c[0] / c[2]), ay = float(y(q) - c[1] / c[2]);
    const double mode[3] = {m[0] - ay * m[2], m[1] + ax * m[2], m[2]};
    for (int d = 0; d < 3; ++d)
      if (const int e = dofs.at(q, d); e >= 0) pc[e] = mode[d];
  }
  const Eigen::VectorXd r = k * pc;

  ForceOperator<double, 2> work(body);
  const std::vector<float> jacobi = inverted_diagonal_blocks(work, kinematics, dofs);
  MultilevelPreconditioner m;
  const LinearOperator product = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = k * v; };
  const bool linear = kinematics == Kinematics::small;
  const kernels::StateView<double> state = body.state_view();
  REQUIRE(m.build(body, dofs, block, jacobi, product, linear, linear ? nullptr : &state));
  CHECK(m.coarse_size() == 3 * centroid.size());
  Eigen::VectorXd z, jacobi_part;
  m.apply(r, z);
  apply_block_jacobi(jacobi, dofs, r, jacobi_part);
  // Probing sums the products over whole aggregates (cancellation ~1e-14 of the entries), which
  // the coarse solve amplifies by its condition number (~1e3 on this beam): measured 3e-13, held
  // at 1e-9. A wrong entry of A_c (a colouring clash, a lost neighbour, a transposed block) gives
  // O(1).
  const double error = (z - jacobi_part - pc).cwiseAbs().maxCoeff() / pc.cwiseAbs().maxCoeff();
  MESSAGE("coarse dofs " << m.coarse_size() << ", relative error " << error);
  CHECK(error < 1e-9);
  // And not trivially: the block-Jacobi part alone is far from P c.
  CHECK((jacobi_part - pc).cwiseAbs().maxCoeff() > 0.1 * pc.cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("the two-level coarse correction inverts K on the coarse space: linear stiffness") {
  check_coarse_correction(Kinematics::small, false, 9 * 2);  // 32 x 6 cells with the clamp: 9 x 2 blocks
}

TEST_CASE("the two-level coarse correction inverts K on the coarse space: tangent far from the reference") {
  check_coarse_correction(Kinematics::finite, false, 9 * 2);
}

TEST_CASE("the coarse space splits blocks across a hole and at a corner: linear stiffness") {
  check_coarse_correction(Kinematics::small, true, 11 * 3 + 2);  // 42 x 12 cells: 11 x 3 blocks, two split
}

TEST_CASE("the coarse space splits blocks across a hole and at a corner: tangent far from the reference") {
  check_coarse_correction(Kinematics::finite, true, 11 * 3 + 2);
}

namespace {

// A beam whose first coarse level (4 x 4 cell aggregates) has 3 x 31 x 6 dofs, with a hierarchy
// forced deeper than the default, which factorises anything this small.
struct ForcedHierarchy {
  test::Cantilever beam;
  DofMap<2> dofs;
  // K assembled, sparse: K^T column by column is K row by row, and K is symmetric.
  SparseTransposed k;
  MultilevelPreconditioner m;
  std::vector<float> jacobi;
  explicit ForcedHierarchy(std::size_t coarsest_dofs, bool holes = false)
      : beam(holes ? beam_with_holes() : test::cantilever(0.6, 0.12, 24, -1e5)),
        dofs(DofMap<2>::of(beam.body.particles)) {
    k = assemble_tangent(beam.body, Kinematics::small, dofs);
    ForceOperator<double, 2> work(beam.body);
    jacobi = inverted_diagonal_blocks(work, Kinematics::small, dofs);
    const LinearOperator product = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = k * v; };
    HierarchySettings settings;
    settings.coarsest_dofs = coarsest_dofs;
    REQUIRE(m.build(beam.body, dofs, 4, jacobi, product, true, nullptr, settings));
  }
};

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace

TEST_CASE("a smoothed-aggregation V-cycle is a symmetric positive definite approximate inverse") {
  ForcedHierarchy f(20);
  const AggregationHierarchy& h = f.m.hierarchy();
  REQUIRE(h.levels() == 3);
  MESSAGE("levels of " << h.dofs(0) << ", " << h.dofs(1) << " and " << h.dofs(2)
                       << " dofs, operator complexity " << h.operator_complexity());
  const Eigen::MatrixXd a = Eigen::MatrixXd(h.matrix(0));
  const Eigen::Index n = a.rows();
  // Symmetric: u.B v = v.B u (forward sweeps before, their adjoints after). Round-off of the
  // cycle's sums (~1e-15 of |B|) separates the two; a cycle with the same sweep order on both
  // sides differs by ~1e-2.
  const Eigen::VectorXd u = random_vector(n, 1), v = random_vector(n, 2);
  Eigen::VectorXd bu, bv;
  h.apply(u, bu);
  h.apply(v, bv);
  CHECK(std::abs(u.dot(bv) - v.dot(bu)) <= 1e-10 * std::abs(u.dot(bv)));
  CHECK(u.dot(bu) > 0);
  CHECK(v.dot(bv) > 0);
  // As a stationary iteration x <- x + B (b - A x) it converges. On this slender beam (coarse
  // nodes 6 deep, then 2) the error after 10 cycles was measured at 3.7e-2 with these three
  // levels and 1.1e-2 with two (rates of 0.72 and 0.64 a cycle); the prolongator smoothed with the
  // wrong sign leaves 1.9, no convergence at all. Held at 0.1, a rate of 0.79.
  const Eigen::VectorXd exact = random_vector(n, 3);
  const Eigen::VectorXd b = a * exact;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), z;
  for (int cycle = 0; cycle < 10; ++cycle) {
    h.apply(b - a * x, z);
    x += z;
  }
  const double reduction = (x - exact).norm() / exact.norm();
  MESSAGE("error after 10 cycles " << reduction);
  CHECK(reduction < 0.1);
}

TEST_CASE("the multilevel preconditioner does not depend on the number of threads") {
  for (const bool holes : {false, true}) {
    ForcedHierarchy f(20, holes);
    const Eigen::VectorXd r = random_vector(f.dofs.count, 4);
    Eigen::VectorXd z1, z2;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      f.m.apply(r, z1);
    }
    f.m.apply(r, z2);
    CHECK((z1.array() == z2.array()).all());
  }
}

TEST_CASE("the V-cycle over split aggregates is symmetric positive definite") {
  // The coarse levels of the beam with holes split their 3 x 3 node blocks where the nodes are not
  // joined through faces; the sweeps' colours keep the parts of a block apart.
  ForcedHierarchy f(20, true);
  const AggregationHierarchy& h = f.m.hierarchy();
  REQUIRE(h.levels() >= 2);
  const Eigen::MatrixXd a = Eigen::MatrixXd(h.matrix(0));
  const Eigen::VectorXd u = random_vector(a.rows(), 5), v = random_vector(a.rows(), 6);
  Eigen::VectorXd bu, bv;
  h.apply(u, bu);
  h.apply(v, bv);
  CHECK(std::abs(u.dot(bv) - v.dot(bu)) <= 1e-10 * std::abs(u.dot(bv)));
  CHECK(u.dot(bu) > 0);
  CHECK(v.dot(bv) > 0);
}

TEST_CASE(
    "conjugate gradients take about as many iterations with the V-cycle as with the exact coarse solve") {
  std::vector<int> iterations;
  for (const std::size_t coarsest : {std::size_t(100000), std::size_t(20)}) {
    ForcedHierarchy f(coarsest);
    const Eigen::VectorXd b = residual_vector(f.beam.body, f.dofs, 1.0);
    const LinearOperator a = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = f.k * v; };
    const LinearOperator m = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { f.m.apply(v, out); };
    Eigen::VectorXd x;
    KrylovSettings ks;
    ks.relative_tolerance = 1e-8;
    ks.max_iterations = 2000;
    const KrylovResult result = conjugate_gradients(a, m, b, x, ks);
    REQUIRE(result.converged);
    CHECK((f.k * x - b).norm() <= 2e-8 * b.norm());
    iterations.push_back(result.iterations);
  }
  MESSAGE("CG iterations: exact coarse solve " << iterations[0] << ", V-cycle " << iterations[1]);
  // The V-cycle is an approximate inverse, so it may cost some iterations more than the exact
  // solve, not many (measured: 56 and 66 with three levels, 62 with two); the prolongator smoothed
  // with the wrong sign takes 100.
  CHECK(iterations[1] <= iterations[0] * 3 / 2);
}
