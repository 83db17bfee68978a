// An approximate inverse of the coarse matrix of the multilevel preconditioners
// (engine/solve/multilevel_preconditioner.h),
// whose cost is linear in its size: one V-cycle of smoothed aggregation (Vanek, Mandel and
// Brezina 1996) over assembled matrices, with a direct factorisation only at the coarsest level.
//
// The nodes of every level carry the dofs of a rigid motion about the node's centroid, as the
// aggregates of particles below them do: on the square lattice three (two translations and the
// rotation), on the cubic lattice six (three translations, three rotations). Nodes are grouped
// into aggregates of `factor` x `factor` (x `factor`) of their lattice, each split into the parts
// whose nodes are joined through the material (engine/solve/lattice_aggregates.h), and the
// tentative prolongator T takes an aggregate's rigid motion (t, psi about its centroid C) to each
// of its nodes n:
//
//   2D:  u_n = tx - psi (y_n - y_C),  v_n = ty + psi (x_n - x_C),  phi_n = psi,
//   3D:  u_n = t + psi x (x_n - x_C),  phi_n = psi,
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

#include "engine/solve/lattice_aggregates.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

struct HierarchySettings {
  // A level of at most this many dofs is factorised directly. Measured on the whole 320 x 200
  // design (the first coarse level 11 000 to 12 000 dofs; one thread): factorised, a stage took
  // 392 ms (164 of them the preconditioner's setup, 38 CG iterations); with the cycle above
  // 4 000 dofs, 311 ms (113 of setup, 42 iterations), the same design. (Before the aggregates
  // were split where the material is, the cycle had cost twice the iterations.)
  std::size_t coarsest_dofs = 4000;
  // The first level is factorised up to this many dofs, if more than coarsest_dofs: the cubic
  // lattice's coarse matrices factorise well past where a V-cycle starts to pay on the square
  // lattice (engine/solve/solver_policy.h, coarse_direct_limit).
  std::size_t first_level_direct_dofs = 0;
  int factor = 3;  // nodes per aggregate side
  int max_levels = 12;
};

class AggregationHierarchy {
 public:
  // a: the first level's matrix (symmetric, or not: the tangent at a deformed state), its nodes.
  // False if the coarsest factorisation fails (a singular matrix).
  // `a` is taken over (swapped out, left empty): Eigen's sparse matrices copy on a move.
  bool build(RowMatrix&& a, AggregateNodes nodes, bool symmetric, const HierarchySettings& settings = {});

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
    int dofs_per_node = 3;  // 6 on the cubic lattice
  };
  static void colour_nodes(Level& level, const AggregateNodes& nodes);
  // One sweep, the colours in order and each node's rows in order (x, y, rotation; on the cubic
  // lattice x, y, z and the rotations) (forward), or all in the reverse order (backward, the
  // forward sweep's adjoint).
  static void gauss_seidel(const Level& level, const Eigen::VectorXd& b, Eigen::VectorXd& x, bool forward);
  void cycle(std::size_t level, const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  std::vector<Level> levels_;
  SparseSolver coarsest_;
};

}  // namespace mpstopo
