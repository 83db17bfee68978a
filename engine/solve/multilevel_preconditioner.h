// The multilevel preconditioner of the Krylov solves of the static stiffness, on either lattice:
//
//   M^-1 r = D^-1 r + P B_c P^T r,   B_c ~ A_c^-1,   A_c = P^T K P
//
// D: the diagonal blocks of K, one a particle (3 x 3 on the square lattice, 6 x 6 on the cubic
// one; block Jacobi, which smooths the short wavelengths); P: the coarse space, the rigid-body
// modes of every aggregate (two translations and one rotation about its centroid on the square
// lattice; three and three on the cubic one), which carry the long wavelengths that block Jacobi
// cannot (a cantilever's bending, a block's twist). An aggregate is a part of a block of B^D
// lattice cells: the block's particles that are joined through shared faces inside it
// (engine/solve/lattice_aggregates.h), so that no aggregate ties together material on two sides
// of a hole, or two members that meet at a corner. Additive, so symmetric positive definite when K
// is, for conjugate gradients.
//
// A_c is found without assembling K, by probing: K couples particles at most E = 2 reach cells
// apart (two bonds). The first part of every block takes the colour of its block,
// (bi mod m, bj mod m[, bk mod m]); a product K v with v the modes of every first part of one
// colour then gives, at each particle, the entries between its aggregate and the one aggregate of
// that colour its row reaches, and its contribution is summed to the block offset that aggregate
// lies at. With B >= 2 E (re = 2 l0, B = 4) a row near one face of its block cannot reach the
// block beyond the opposite face, so m = 2 colours an axis serve (4 products a mode on the square
// lattice, 8 on the cubic one); otherwise m = 2 ceil(E / B) + 1. The further parts of split blocks
// are coloured greedily, each unlike every further part within two couplings of it, and their
// entries summed by aggregate. About 2^D / B^D of the fine unknowns' products in all.
// On the square lattice the linear stiffness's A_c is instead written bond by bond
// (multilevel_preconditioner.cpp), without a product.
//
// B_c is one V-cycle of smoothed aggregation over A_c and coarser levels
// (engine/solve/aggregation_hierarchy.h), which is A_c's exact inverse when A_c is small enough to
// factorise (HierarchySettings: the cubic lattice's coarse matrices are factorised up to 30 000
// unknowns, engine/solve/solver_policy.h): the cost of an application is then linear in the
// particle count, where a factorisation of A_c at a million particles is not.
//
// The products are the caller's: the linear model's force kernel for the linear stiffness, or
// Jacobian-vector products of the finite-kinematics forces for the tangent at a Newton iterate
// far from the reference configuration (not symmetric).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/dof_map.h"
#include "engine/solve/aggregation_hierarchy.h"
#include "engine/solve/krylov.h"
#include "engine/solve/solver_policy.h"

namespace mpstopo {

template <int Dimension>
class MultilevelPreconditioner {
 public:
  // Unknowns of a particle, and rigid modes of an aggregate: 3 on the square lattice, 6 on the cubic.
  static constexpr int unknowns = ParticleFlags<Dimension>::dofs;

  // jacobi: the inverted diagonal blocks of K (inverted_diagonal_blocks below); stiffness: products
  // K v over the free unknowns; symmetric: whether K is; deformed: the state K is the tangent at
  // (the rigid modes then turn about its positions), or null for the linear stiffness of the
  // reference. False if the coarse matrix is singular.
  template <class Real>
  bool build(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs, int block,
             std::vector<float> jacobi, const LinearOperator& stiffness, bool symmetric,
             const std::type_identity_t<StateViewOf<Real, Dimension>>* deformed,
             const HierarchySettings& hierarchy = {});

  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;
  // z += P B_c P^T r, the coarse part of apply (z sized as r).
  void add_coarse_correction(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  std::size_t coarse_size() const { return std::size_t(coarse_dofs_); }
  // The levels below the particles': 1 when A_c is factorised, more for the V-cycle.
  int coarse_levels() const { return coarse_.levels(); }
  const AggregationHierarchy& hierarchy() const { return coarse_; }

 private:
  const DofMap<Dimension>* dofs_ = nullptr;
  std::vector<float> jacobi_;                          // inverted diagonal blocks, unknowns^2 a particle
  std::vector<std::int32_t> aggregate_;                // per particle
  std::vector<std::uint32_t> member_start_, members_;  // each aggregate's particles, ascending
  std::vector<float> arm_;  // per particle: x - xc, y - yc[, z - zc] to its aggregate's centroid
  int coarse_dofs_ = 0;
  AggregationHierarchy coarse_;
};

extern template class MultilevelPreconditioner<2>;
extern template class MultilevelPreconditioner<3>;

// The aggregates' side and the coarse levels of a lattice's policy for a body of `particles`
// particles: the larger aggregates where the smaller would give a coarse matrix of more than
// coarse_direct_limit unknowns (engine/solve/solver_policy.h), never narrower than the two bonds a
// row of K reaches across, which the probes of the coarse matrix need; the first coarse level
// factorised up to coarse_direct_limit unknowns.
struct MultilevelShape {
  int block = 4;
  HierarchySettings hierarchy;
};
template <int Dimension>
MultilevelShape multilevel_shape(const SolverPolicy& policy, std::size_t particles, int reach) {
  MultilevelShape shape;
  const int b = policy.aggregate_block;
  const double cells = Dimension == 3 ? double(b * b * b) : double(b * b);
  const bool large =
      double(ParticleFlags<Dimension>::dofs) * double(particles) / cells > policy.coarse_direct_limit;
  shape.block = std::max(large ? policy.large_aggregate_block : b, 2 * reach);
  shape.hierarchy.first_level_direct_dofs = std::size_t(std::max(0, policy.coarse_direct_limit));
  return shape;
}

// The inverted diagonal blocks of K over the free unknowns (identity on fixed ones), in single
// precision, unknowns^2 a particle: the block-Jacobi part of the preconditioners. The square
// lattice's linear stiffness's blocks are written bond by bond; the others come from the
// tangent's bond-by-bond derivatives (engine/model/tangent.h) about `state`, or the body's own
// state if null.
template <class Real, int Dimension>
std::vector<float> inverted_diagonal_blocks(
    const Body<Real, Dimension>& body, Kinematics kinematics, const DofMap<Dimension>& dofs,
    const std::type_identity_t<StateViewOf<Real, Dimension>>* state = nullptr);

// out = D^-1 v with the blocks above.
template <int Dimension>
void apply_block_jacobi(const std::vector<float>& blocks, const DofMap<Dimension>& dofs,
                        const Eigen::VectorXd& v, Eigen::VectorXd& out);

}  // namespace mpstopo
