// The tangent stiffness K = -dF/dq of the discrete forces, assembled as a sparse matrix over the
// free unknowns q of every particle: (ux, uy, theta) on the square lattice, (ux, uy, uz, tx, ty,
// tz) on the cubic one.
//
// K is the exact derivative of the kernels' equations (kernels/bond_model.h and
// kernels/bond_model_3d.h evaluated with dual numbers), so Newton's method on it converges
// quadratically to the equilibrium of the same forces the explicit solver integrates. Through the
// hydrostatic term sigbar_m of (11), the force on i depends on the neighbours of its neighbours: a
// row couples particles up to two bonds away. For small kinematics K is the (constant, symmetric)
// stiffness of a linear model; for finite kinematics the paper's forces are not the gradient of an
// energy, and K is not symmetric. One code over both lattices; what differs (the unknowns, the
// bond's kinematics, the rotations as angles or quaternions) is the lattice's traits in
// tangent.cpp.
#pragma once

#include <Eigen/SparseCore>
#include <functional>
#include <type_traits>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/dof_map.h"

namespace mpstopo {

// Column-major storage of K^T, i.e. K row by row: column c of the result holds the
// derivatives of equation c. Solvers use it directly for symmetric K and through a transpose
// solve otherwise.
using SparseTransposed = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// About `state` (the displacements and rotations of every particle; on the cubic lattice the
// rotation vectors, whose quaternions are found here), or the body's own state if null.
template <class Real, int Dimension>
SparseTransposed assemble_tangent(const Body<Real, Dimension>& body, Kinematics kinematics,
                                  const DofMap<Dimension>& dofs,
                                  const std::type_identity_t<StateViewOf<Real, Dimension>>* state = nullptr);

// The diagonal blocks of K (3 x 3 or 6 x 6), computed bond by bond without assembling K (the
// block-Jacobi part of the preconditioners), in a pass over each particle's bonds: sink(p, block)
// is called once per particle, from parallel tasks, with block[unknowns row + col].
template <class Real, int Dimension>
void tangent_diagonal_blocks(const Body<Real, Dimension>& body, Kinematics kinematics,
                             const std::function<void(std::size_t, const double*)>& sink,
                             const std::type_identity_t<StateViewOf<Real, Dimension>>* state = nullptr);

}  // namespace mpstopo
