// A two-level preconditioner for the matrix-free Krylov solves of the cubic lattice's linear
// stiffness (engine/solve/newton_step.h, NewtonStep<Real, 3>):
//
//   M^-1 r = D^-1 r + T A_c^-1 T^T r,   A_c = T^T K T,
//
// D the 6 x 6 diagonal blocks of K (block Jacobi: the short wavelengths), T the six rigid-body
// modes (three translations, three rotations about the centroid) of every aggregate of B x B x B
// lattice cells (the long wavelengths: a beam's bending, a block's twist), A_c factorised by
// CHOLMOD. The 3D counterpart of the 2D multilevel preconditioner's first level
// (engine/solve/multilevel_preconditioner.h), without its splitting of aggregates at holes and
// without its coarser levels: a solid body, and a coarse matrix small enough to factorise.
//
// A_c is found by probing: K couples particles at most E = 2 reach cells apart (two bonds), so for
// B >= E an aggregate meets only the 26 aggregates around it, and with the aggregates coloured by
// (ai mod 3, aj mod 3, ak mod 3) each of its rows meets at most one of a colour: 27 x 6 products
// K v give every entry. For B >= 2 E (always, with re = 2 l0 and B >= 4) two colours an axis
// suffice: a row of K within E of one face of its aggregate meets no cell of the aggregate beyond
// the opposite face, so the rows of T_b^T K v are summed apart by the face they lie near, and
// 8 x 6 products give the same entries, to the last bit (README, "Three dimensions": the setup's
// time). Additive, so symmetric positive definite when K is (conjugate gradients).
//
// A_c^-1 is CHOLMOD's factorisation up to `direct_limit` coarse unknowns. Above, where the
// factorisation's fill would grow faster than A_c (at 10^6 particles and 4^3 cells, 94 000
// unknowns and 4.7 GB at the peak), it is one V-cycle of smoothed aggregation over A_c and coarser
// levels (engine/solve/aggregation_hierarchy.h, its nodes the aggregates with six dofs each):
// the preconditioner is then multilevel, and its cost linear in the body's size.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/tangent_3d.h"
#include "engine/solve/aggregation_hierarchy.h"
#include "engine/solve/krylov.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {

class TwoLevelPreconditioner3 {
 public:
  // stiffness: K v over the free unknowns (dofs' numbering), K the linear stiffness about the
  // reference; or, about_state, the finite-kinematics tangent about the body's state (not
  // symmetric: the diagonal blocks are that tangent's, the rigid modes turn about the particles'
  // positions, A_c is factorised by LU and not symmetrised). False if the coarse matrix is singular.
  template <class Real>
  bool build(const Body<Real, 3>& body, const DofMap<3>& dofs, int block, const LinearOperator& stiffness,
             std::size_t direct_limit = 30000, const HierarchySettings& hierarchy = {},
             bool about_state = false);

  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;
  // z += T A_c^-1 T^T r, the coarse part of apply (z sized as r).
  void add_coarse_correction(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  std::size_t coarse_size() const { return std::size_t(coarse_dofs_); }
  // The levels below the particles': 1 when A_c is factorised, more for the V-cycle.
  int coarse_levels() const { return multilevel_ ? hierarchy_.levels() : 1; }
  const AggregationHierarchy& hierarchy() const { return hierarchy_; }
  double setup_seconds() const { return setup_seconds_; }

 private:
  // v = T c (prolongation) and c = T^T v (restriction) over the free unknowns.
  void prolong(const Eigen::VectorXd& c, Eigen::VectorXd& v) const;
  void restrict_to(const Eigen::VectorXd& v, Eigen::VectorXd& c) const;

  const DofMap<3>* dofs_ = nullptr;
  std::vector<float> jacobi_;                          // inverted diagonal blocks, 36 a particle
  std::vector<std::int32_t> aggregate_;                // per particle
  std::vector<std::uint32_t> member_start_, members_;  // each aggregate's particles, ascending
  std::vector<float> arm_;                             // per particle: x - xc, y - yc, z - zc
  std::vector<std::int32_t> coarse_first_;             // per aggregate: its first coarse unknown, -1: none
  int coarse_dofs_ = 0;
  SparseSolver coarse_;
  bool multilevel_ = false;  // A_c^-1 by hierarchy_'s V-cycle instead of coarse_
  AggregationHierarchy hierarchy_;
  double setup_seconds_ = 0;
};

}  // namespace mpstopo
