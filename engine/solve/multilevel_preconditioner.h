// A multilevel preconditioner for the Krylov solves of the static stiffness:
//
//   M^-1 r = D^-1 r + P B_c P^T r,   B_c ~ A_c^-1,   A_c = P^T K P
//
// D: the 3 x 3 diagonal blocks of K (block Jacobi, which smooths the short wavelengths); P: the
// coarse space, three rigid-body modes (two translations, one rotation about the centroid) of every
// aggregate, which carries the long wavelengths that block Jacobi cannot (a cantilever's bending).
// An aggregate is a part of a block of B x B lattice cells: the block's particles that are joined
// through shared faces inside it (engine/solve/lattice_aggregates.h), so that no aggregate ties
// together material on two sides of a hole, or two members that meet at a corner. Additive, so
// symmetric positive definite when K is, for conjugate gradients.
//
// A_c is found without assembling K, by probing: K couples particles at most two bonds apart, so
// an aggregate meets only the aggregates of the blocks next to its own (for B = 4 and bonds of
// 2 l0), and colouring the first part of every block by (ai mod 3, aj mod 3), and the further
// parts of split blocks greedily, leaves at most one aggregate of each colour coupled to any
// other. One product K v per colour and mode (27 for a full lattice, a few more a design with
// holes) then gives every entry of A_c: about 3 / B^2 of the fine dofs.
// B_c is one V-cycle of smoothed aggregation over A_c and coarser levels
// (engine/solve/aggregation_hierarchy.h), which is A_c's exact inverse when A_c is small enough to
// factorise (by CHOLMOD for a symmetric K, UMFPACK otherwise): the cost of an application is then
// linear in the particle count, where a factorisation of A_c at a million particles is not.
//
// The products are the caller's: the linear model's force kernel for the linear stiffness, or
// Jacobian-vector products of the finite-kinematics forces for the tangent at a Newton iterate
// far from the reference configuration (not symmetric).
#pragma once

#include <Eigen/Core>
#include <type_traits>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/force_operator.h"
#include "engine/model/tangent.h"
#include "engine/solve/aggregation_hierarchy.h"
#include "engine/solve/krylov.h"

namespace mpstopo {

class MultilevelPreconditioner {
 public:
  // jacobi: the inverted diagonal blocks of K (inverted_diagonal_blocks below); stiffness: products
  // K v over the free dofs; symmetric: whether K is; deformed: the state K is the tangent at (the
  // rigid modes then turn about its positions), or null for the linear stiffness of the
  // reference. False if the coarse matrix is singular.
  template <class Real>
  bool build(const Body<Real, 2>& body, const DofMap<2>& dofs, int block, std::vector<float> jacobi,
             const LinearOperator& stiffness, bool symmetric,
             const std::type_identity_t<kernels::StateView<Real>>* deformed,
             const HierarchySettings& hierarchy = {});

  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  std::size_t coarse_size() const { return std::size_t(coarse_dofs_); }
  const AggregationHierarchy& hierarchy() const { return coarse_; }

 private:
  const DofMap<2>* dofs_ = nullptr;
  std::vector<float> jacobi_;                          // inverted diagonal blocks, 9 per particle
  std::vector<std::int32_t> aggregate_;                // per particle
  std::vector<std::uint32_t> member_start_, members_;  // each aggregate's particles, ascending
  std::vector<float> arm_x_,
      arm_y_;  // per particle: x - xc, y - yc to its aggregate's centroid
  int coarse_dofs_ = 0;
  AggregationHierarchy coarse_;
};

// The inverted 3 x 3 diagonal blocks of K over the free dofs (identity for fixed ones), in single
// precision, 9 per particle: the block-Jacobi part of the preconditioners. For small kinematics
// they are probed with the linear model's force kernel in the columns of `work` (particles
// coloured by (i mod m, j mod m), m = 2 reach + 1, so that no two of a colour couple: 3 m^2
// products); for finite kinematics they come from the tangent's bond-by-bond derivatives
// (engine/model/tangent.h) about `state`, or the body's own state if null. The body is only read.
template <class Real>
std::vector<float> inverted_diagonal_blocks(ForceOperator<Real, 2>& work, Kinematics kinematics,
                                            const DofMap<2>& dofs,
                                            const kernels::StateView<Real>* state = nullptr);

// out = D^-1 v with the blocks above.
void apply_block_jacobi(const std::vector<float>& blocks, const DofMap<2>& dofs, const Eigen::VectorXd& v,
                        Eigen::VectorXd& out);

}  // namespace mpstopo
