// The multilevel preconditioner's parts are found by probing the force kernel, or written bond by
// bond, not from an assembled K; here they are held against the assembled stiffness
// (engine/model/tangent.h), on both lattices where the code is shared.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <random>

#include "engine/model/tangent.h"
#include "engine/optimize/topology_change.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/krylov.h"
#include "engine/solve/multilevel_preconditioner.h"
#include "engine/solve/sparse_solver.h"
#include "tests/test_support_3d.h"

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
  const std::vector<float> inverse = inverted_diagonal_blocks(beam.body, Kinematics::small, dofs);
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

// A block of 13 x 9 x 8 cells of the cubic lattice, clamped at x < l0; with holes, a slot one cell
// wide through z (i = 5, j = 1 .. 7) that splits the 4 x 4 x 4 blocks (4..7, 4..7, k) into two
// parts joined only outside them.
Body<double, 3> block_with_slot(bool holes) {
  Body<double, 3> body = test::block(13, 9, 8, 0.01);
  if (holes) {
    std::vector<bool> keep(body.size(), true);
    for (std::size_t q = 0; q < body.size(); ++q)
      if (body.particles.i[q] == 5 && body.particles.j[q] >= 1 && body.particles.j[q] <= 7) keep[q] = false;
    change_topology(body, keep, {});
  }
  for (std::size_t q = 0; q < body.size(); ++q)
    if (body.particles.i[q] == 0) body.particles.flags[q] = ParticleFlags<3>::support;
  return body;
}

template <int D>
Body<double, D> coarse_test_body(bool holes) {
  if constexpr (D == 3)
    return block_with_slot(holes);
  else
    return holes ? beam_with_holes().body : test::cantilever(0.3, 0.06, 6, -1e5).body;
}

// P c at particle q for the rigid modes c of its aggregate, arm a from the aggregate's centroid:
// on the square lattice (cx - ay ct, cy + ax ct, ct), on the cubic one (t + psi x a, psi).
template <int D>
std::array<double, ParticleFlags<D>::dofs> rigid_motion(const std::array<double, ParticleFlags<D>::dofs>& c,
                                                        const double* a) {
  if constexpr (D == 2)
    return {c[0] - a[1] * c[2], c[1] + a[0] * c[2], c[2]};
  else
    return {c[0] + c[4] * a[2] - c[5] * a[1],
            c[1] + c[5] * a[0] - c[3] * a[2],
            c[2] + c[3] * a[1] - c[4] * a[0],
            c[3],
            c[4],
            c[5]};
}

// M^-1 r = D^-1 r + P A_c^-1 P^T r with A_c = P^T K P, so for r = K P c the coarse part returns P c
// exactly, symmetric K or not. P is built here from its definition (rigid modes of the parts of
// 4^D cell blocks joined through faces, found by a flood fill of each block), and the products
// come from the assembled K, independently of the force kernel.
template <int D>
void check_coarse_correction(Kinematics kinematics, bool holes, std::size_t expected_aggregates,
                             int block = 4) {
  constexpr int n = ParticleFlags<D>::dofs;
  Body<double, D> body = coarse_test_body<D>(holes);
  if (kinematics == Kinematics::finite) test::randomise_state(body, 0.02, 0.4);  // far from the reference
  const DofMap<D> dofs = DofMap<D>::of(body.particles);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_tangent(body, kinematics, dofs)).transpose();

  // The tangent's rigid modes turn about the deformed positions.
  const bool deformed = kinematics == Kinematics::finite;
  const auto& pp = body.particles;
  const auto position = [&](std::size_t q) {
    std::array<double, 3> x{body.x0(q) + (deformed ? pp.ux[q] : 0.0),
                            body.y0(q) + (deformed ? pp.uy[q] : 0.0), 0.0};
    if constexpr (D == 3) x[2] = body.z0(q) + (deformed ? pp.uz[q] : 0.0);
    return x;
  };
  const auto cell = [&](std::size_t q) {
    if constexpr (D == 3)
      return std::array<int, 3>{pp.i[q], pp.j[q], pp.k[q]};
    else
      return std::array<int, 3>{pp.i[q], pp.j[q], 0};
  };
  const auto floor_div = [block](int a) { return a >= 0 ? a / block : -((-a + block - 1) / block); };
  const auto block_of = [&](std::size_t q) {
    const std::array<int, 3> c = cell(q);
    return std::array<int, 3>{floor_div(c[0]), floor_div(c[1]), floor_div(c[2])};
  };
  // Each particle's aggregate: its block and the first particle of its part.
  std::vector<std::array<int, 4>> key_of(body.size(), {0, 0, 0, -1});
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (key_of[q][3] >= 0) continue;
    const std::array<int, 3> b = block_of(q);
    std::vector<std::size_t> stack{q};
    key_of[q] = {b[0], b[1], b[2], int(q)};
    while (!stack.empty()) {
      const std::size_t a = stack.back();
      stack.pop_back();
      for (int d = 0; d < D; ++d)
        for (const int side : {1, -1}) {
          std::array<int, 3> c = cell(a);
          c[std::size_t(d)] += side;
          const std::int32_t r = D == 3 ? body.index.find(c[0], c[1], c[2]) : body.index.find(c[0], c[1]);
          if (r < 0 || key_of[std::size_t(r)][3] >= 0 || block_of(std::size_t(r)) != b) continue;
          key_of[std::size_t(r)] = {b[0], b[1], b[2], int(q)};
          stack.push_back(std::size_t(r));
        }
    }
  }
  std::map<std::array<int, 4>, std::array<double, 4>> centroid;  // sums of x, y, z, count
  for (std::size_t q = 0; q < body.size(); ++q) {
    auto& c = centroid[key_of[q]];
    const std::array<double, 3> x = position(q);
    c[0] += x[0], c[1] += x[1], c[2] += x[2], c[3] += 1;
  }
  if (expected_aggregates > 0) CHECK(centroid.size() == expected_aggregates);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::map<std::array<int, 4>, std::array<double, n>> coarse;  // random modes per aggregate
  for (const auto& [key, c] : centroid) {
    auto& m = coarse[key];
    for (int d = 0; d < n; ++d) m[std::size_t(d)] = u(rng) * (d < D ? 1e-4 : 1e-3);
  }
  Eigen::VectorXd pc = Eigen::VectorXd::Zero(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const auto& c = centroid[key_of[q]];
    const std::array<double, 3> x = position(q);
    // The preconditioner keeps the arms in single precision; so does the reference.
    double a[3];
    for (int d = 0; d < 3; ++d) a[d] = float(x[std::size_t(d)] - c[std::size_t(d)] / c[3]);
    const std::array<double, n> mode = rigid_motion<D>(coarse[key_of[q]], a);
    for (int d = 0; d < n; ++d)
      if (const int e = dofs.at(q, d); e >= 0) pc[e] = mode[std::size_t(d)];
  }
  const Eigen::VectorXd r = k * pc;

  const std::vector<float> jacobi = inverted_diagonal_blocks(body, kinematics, dofs);
  MultilevelPreconditioner<D> m;
  const LinearOperator product = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = k * v; };
  const bool linear = kinematics == Kinematics::small;
  const StateViewOf<double, D> state = body.state_view();
  REQUIRE(m.build(body, dofs, block, jacobi, product, linear, linear ? nullptr : &state));
  CHECK(m.coarse_size() == std::size_t(n) * centroid.size());
  Eigen::VectorXd z, jacobi_part;
  m.apply(r, z);
  apply_block_jacobi(jacobi, dofs, r, jacobi_part);
  // Probing sums the products over whole aggregates (cancellation ~1e-14 of the entries), which
  // the coarse solve amplifies by its condition number (~1e3 on these bodies): measured 3e-13 to
  // 4e-12, held at 1e-9. A wrong entry of A_c (a colouring clash, a lost neighbour, a transposed
  // block, a part summed with its block's first) gives O(1).
  const double error = (z - jacobi_part - pc).cwiseAbs().maxCoeff() / pc.cwiseAbs().maxCoeff();
  MESSAGE(D << "D, " << std::string(linear ? "linear" : "tangent") << std::string(holes ? ", holes" : "")
            << ", aggregates of " << block << " cells: coarse dofs " << m.coarse_size() << ", relative error "
            << error);
  CHECK(error < 1e-9);
  // And not trivially: the block-Jacobi part alone is far from P c.
  CHECK((jacobi_part - pc).cwiseAbs().maxCoeff() > 0.1 * pc.cwiseAbs().maxCoeff());
}

using test::Cubic;
using test::Square;

}  // namespace

// Square: 32 x 6 cells with the clamp, 9 x 2 blocks; with holes 42 x 12 cells, 11 x 3 blocks, two
// split. Cubic: 4 x 3 x 2 blocks; with the slot the two blocks (1, 1, k) split.
TEST_CASE_TEMPLATE("the coarse correction inverts K on the coarse space: linear stiffness", L, Square,
                   Cubic) {
  constexpr int D = L::dimension;
  check_coarse_correction<D>(Kinematics::small, false, D == 2 ? 9 * 2 : 4 * 3 * 2);
}

TEST_CASE_TEMPLATE("the coarse correction inverts K on the coarse space: tangent far from the reference", L,
                   Square, Cubic) {
  constexpr int D = L::dimension;
  check_coarse_correction<D>(Kinematics::finite, false, D == 2 ? 9 * 2 : 4 * 3 * 2);
}

// Aggregates of 3 cells, narrower than twice K's reach, take 3 colours an axis (9 probes a mode on
// the square lattice, 27 on the cubic); of 4 and 5, 2 an axis, each row summed by the side of its
// aggregate it lies near.
TEST_CASE_TEMPLATE("the coarse correction inverts K on the coarse space: aggregates of 3 to 5 cells", L,
                   Square, Cubic) {
  constexpr int D = L::dimension;
  for (const int block : {3, 4, 5}) {
    check_coarse_correction<D>(Kinematics::small, true, 0, block);
    check_coarse_correction<D>(Kinematics::finite, true, 0, block);
  }
}

TEST_CASE_TEMPLATE("the coarse space splits blocks across a hole and at a corner: linear stiffness", L,
                   Square, Cubic) {
  constexpr int D = L::dimension;
  check_coarse_correction<D>(Kinematics::small, true, D == 2 ? 11 * 3 + 2 : 4 * 3 * 2 + 2);
}

TEST_CASE_TEMPLATE(
    "the coarse space splits blocks across a hole and at a corner: tangent far from the reference", L, Square,
    Cubic) {
  constexpr int D = L::dimension;
  check_coarse_correction<D>(Kinematics::finite, true, D == 2 ? 11 * 3 + 2 : 4 * 3 * 2 + 2);
}

namespace {

// A beam whose first coarse level (4 x 4 cell aggregates) has 3 x 31 x 6 dofs, with a hierarchy
// forced deeper than the default, which factorises anything this small.
struct ForcedHierarchy {
  test::Cantilever beam;
  DofMap<2> dofs;
  // K assembled, sparse: K^T column by column is K row by row, and K is symmetric.
  SparseTransposed k;
  MultilevelPreconditioner<2> m;
  std::vector<float> jacobi;
  explicit ForcedHierarchy(std::size_t coarsest_dofs, bool holes = false)
      : beam(holes ? beam_with_holes() : test::cantilever(0.6, 0.12, 24, -1e5)),
        dofs(DofMap<2>::of(beam.body.particles)) {
    k = assemble_tangent(beam.body, Kinematics::small, dofs);
    jacobi = inverted_diagonal_blocks(beam.body, Kinematics::small, dofs);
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

namespace {

// 13 x 9 x 10 cells, less a hole of 3 x 3 cells through z; clamped at x = 0, held in uy beside it.
Body<double, 3> holed_block() {
  constexpr double l0 = 0.01;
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

}  // namespace

TEST_CASE(
    "cubic lattice, multilevel coarse solve: A_c equals T^T K T and conjugate gradients find the direct answer") {
  constexpr double l0 = 0.01;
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
  MultilevelPreconditioner<3> exact, multilevel;
  const std::vector<float> jacobi = inverted_diagonal_blocks(body, Kinematics::small, dofs);
  REQUIRE(exact.build(body, dofs, block, jacobi, product, true, nullptr));
  CHECK(exact.coarse_levels() == 1);
  // Forced: every coarse matrix by the V-cycle, over nodes in blocks of 2 (5 x 3 x 4 nodes, then
  // 3 x 2 x 2 of 72 unknowns, factorised).
  HierarchySettings settings;
  settings.factor = 2;
  settings.coarsest_dofs = 100;
  REQUIRE(multilevel.build(body, dofs, block, jacobi, product, true, nullptr, settings));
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
    const MultilevelPreconditioner<3>& pre = pass == 0 ? exact : multilevel;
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
