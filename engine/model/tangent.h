// The tangent stiffness K = -dF/dq of the discrete forces, assembled as a sparse matrix over
// the free degrees of freedom q = (ux, uy, theta) of every particle.
//
// K is the exact derivative of the kernels' equations (kernels/bond_model.h evaluated with
// dual numbers), so Newton's method on it converges quadratically to the equilibrium of the
// same forces the explicit solver integrates. Through the hydrostatic term sigbar_m of (11),
// the force on i depends on the neighbours of its neighbours: a row couples particles up to
// two bonds away. For small kinematics K is the (constant, symmetric) stiffness of a linear
// model; for finite kinematics the paper's forces are not the gradient of an energy, and K
// is not symmetric.
#pragma once

#include <Eigen/SparseCore>
#include <functional>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/dof_map.h"

namespace mpstopo {

// Column-major storage of K^T, i.e. K row by row: column c of the result holds the
// derivatives of equation c. Solvers use it directly for symmetric K and through a transpose
// solve otherwise.
using SparseTransposed = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// About `state` (displacement and rotation per particle), or the body's own state if null.
template <class Real>
SparseTransposed assemble_tangent(const Body<Real, 2>& body, Kinematics kinematics, const DofMap<2>& dofs,
                                  const kernels::StateView<Real>* state = nullptr);

// The 3 x 3 diagonal blocks of K, computed bond by bond without assembling K (the
// block-Jacobi preconditioner of the matrix-free solves): sink(p, block) is called once per
// particle, from parallel tasks, with block[3 row + col], rows and columns x, y, theta.
template <class Real>
void tangent_diagonal_blocks(const Body<Real, 2>& body, Kinematics kinematics,
                             const std::function<void(std::size_t, const double*)>& sink,
                             const kernels::StateView<Real>* state = nullptr);

}  // namespace mpstopo
