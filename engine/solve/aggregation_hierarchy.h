// An approximate inverse of the coarse matrix of the multilevel preconditioner
// (engine/solve/multilevel_preconditioner.h), whose cost is linear in its size: one V-cycle of
// smoothed aggregation (Vanek, Mandel and Brezina 1996) over assembled matrices, with a direct
// factorisation only at the coarsest level.
//
// The nodes of every level carry three dofs, the two translations and the rotation of a rigid
// motion about the node's centroid, as the aggregates of particles below them do. Nodes are
// grouped into aggregates of `factor` x `factor` of their lattice, and the tentative prolongator
// T takes an aggregate's rigid motion (tx, ty, psi about its centroid C) to each of its nodes n:
//
//   u_n = tx - psi (y_n - y_C),  v_n = ty + psi (x_n - x_C),  phi_n = psi,
//
// so that the rigid motions of the body lie in every coarse space (the near-null space of
// elasticity). The prolongator is T smoothed by one damped Jacobi step,
// P = (I - omega D^-1 A) T with omega = 4 / (3 lambda_max(D^-1 A)), which makes the coarse basis
// functions overlap and the V-cycle's convergence independent of the number of levels;
// A_next = P^T A P (Galerkin). Smoother: one forward Gauss-Seidel sweep before the coarse
// correction and one backward sweep after it, so that the cycle is a symmetric operator for a
// symmetric A (conjugate gradients need that). The sweeps go colour by colour, the nodes of a
// colour in parallel (no two of them are coupled), so the result does not depend on the number
// of threads.
//
// When the first level is already small (`coarsest_dofs`) the cycle is its direct solution.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/solve/sparse_solver.h"

namespace mpstopo {

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// The nodes of a level, three dofs each (3 n, 3 n + 1, 3 n + 2: x, y, rotation).
struct AggregateNodes {
  std::vector<std::int32_t> i, j;  // the node's position on its level's lattice of aggregates
  std::vector<double> x, y;        // its centroid, about which its rotation turns
  std::vector<double> weight;      // particles it stands for (the weights of centroids)
  std::size_t size() const { return i.size(); }
};

// Points of a lattice grouped into blocks of factor x factor lattice cells: the blocks met,
// numbered by first appearance, each a node at the weighted centroid of its points. The first
// coarse level (particles into 4 x 4-cell aggregates, engine/solve/multilevel_preconditioner.h)
// and every coarser one (nodes into 3 x 3-node aggregates) are made so.
struct LatticePoint {
  int i = 0, j = 0;      // on the lattice being grouped
  double x = 0, y = 0;   // where it is
  double weight = 1;     // of its position in the centroid
  bool included = true;  // false: it joins no block
};

struct LatticeBlocks {
  AggregateNodes nodes;                // (i, j) of a node: its block on the block lattice
  std::vector<std::int32_t> block_of;  // each point's block, -1 for a point left out
  // The block at (bi, bj) on the block lattice, or -1 where no point fell. A dense map: lookups
  // are per point and per neighbour, and a tree map costs seconds at 10^6 particles.
  std::int32_t find(int bi, int bj) const {
    if (bi < i0 || bj < j0 || bi >= i0 + width || bj >= j0 + height) return -1;
    return number[std::size_t(bj - j0) * std::size_t(width) + std::size_t(bi - i0)];
  }
  int i0 = 0, j0 = 0, width = 0, height = 0;
  std::vector<std::int32_t> number;
};

inline int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// point_of(k) -> LatticePoint for k = 0 .. n - 1.
template <class PointOf>
LatticeBlocks group_into_blocks(std::size_t n, int factor, PointOf&& point_of) {
  LatticeBlocks g;
  g.block_of.assign(n, -1);
  if (n == 0) return g;
  int imin = point_of(0).i, imax = imin, jmin = point_of(0).j, jmax = jmin;
  for (std::size_t k = 1; k < n; ++k) {
    const LatticePoint pt = point_of(k);
    imin = std::min(imin, pt.i), imax = std::max(imax, pt.i);
    jmin = std::min(jmin, pt.j), jmax = std::max(jmax, pt.j);
  }
  g.i0 = floor_div(imin, factor), g.j0 = floor_div(jmin, factor);
  g.width = floor_div(imax, factor) - g.i0 + 1, g.height = floor_div(jmax, factor) - g.j0 + 1;
  g.number.assign(std::size_t(g.width) * std::size_t(g.height), -1);
  AggregateNodes& nodes = g.nodes;
  for (std::size_t k = 0; k < n; ++k) {
    const LatticePoint pt = point_of(k);
    if (!pt.included) continue;
    const int bi = floor_div(pt.i, factor), bj = floor_div(pt.j, factor);
    std::int32_t& b = g.number[std::size_t(bj - g.j0) * std::size_t(g.width) + std::size_t(bi - g.i0)];
    if (b < 0) {
      b = std::int32_t(nodes.size());
      nodes.i.push_back(bi);
      nodes.j.push_back(bj);
      nodes.x.push_back(0);
      nodes.y.push_back(0);
      nodes.weight.push_back(0);
    }
    g.block_of[k] = b;
    nodes.x[std::size_t(b)] += pt.weight * pt.x;
    nodes.y[std::size_t(b)] += pt.weight * pt.y;
    nodes.weight[std::size_t(b)] += pt.weight;
  }
  for (std::size_t b = 0; b < nodes.size(); ++b) {
    nodes.x[b] /= nodes.weight[b];
    nodes.y[b] /= nodes.weight[b];
  }
  return g;
}

struct HierarchySettings {
  // A level of at most this many dofs is factorised directly. Measured on the 320 x 200
  // cantilever (12 150 coarse dofs): from rest the cycle was the faster (54 CG iterations,
  // 0.25 s, against 48 and 0.30 s), but over the whole design factorising only below 4 000 dofs
  // cost 349 ms of Krylov iterations a stage against 181 ms, and changed the design.
  std::size_t coarsest_dofs = 20000;
  int factor = 3;  // nodes per aggregate side
  int max_levels = 12;
};

class AggregationHierarchy {
 public:
  // a: the first level's matrix (symmetric, or not: the tangent at a deformed state), its nodes.
  // False if the coarsest factorisation fails (a singular matrix).
  bool build(RowMatrix a, AggregateNodes nodes, bool symmetric, const HierarchySettings& settings = {});

  // x ~ A^-1 b: one V-cycle from x = 0, or the direct solution if there is one level.
  void apply(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  int levels() const { return int(levels_.size()); }
  std::size_t dofs(int level) const { return std::size_t(levels_[std::size_t(level)].a.rows()); }
  const RowMatrix& matrix(int level) const { return levels_[std::size_t(level)].a; }
  // Nonzeros of all levels' matrices over those of the first (the operator complexity).
  double operator_complexity() const;

 private:
  struct Level {
    RowMatrix a;
    Eigen::VectorXd inverse_diagonal;
    RowMatrix prolongator;  // to this level from the next coarser one (its transpose restricts)
    // The nodes by colour, colour_start[c] .. colour_start[c + 1]: no two of a colour are coupled.
    std::vector<std::uint32_t> colour_start, colour_nodes;
  };
  static void colour_nodes(Level& level, const AggregateNodes& nodes);
  // One sweep, the colours in order and each node's rows x, y, rotation (forward), or all in the
  // reverse order (backward, the forward sweep's adjoint).
  static void gauss_seidel(const Level& level, const Eigen::VectorXd& b, Eigen::VectorXd& x, bool forward);
  void cycle(std::size_t level, const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  std::vector<Level> levels_;
  SparseSolver coarsest_;
};

}  // namespace mpstopo
