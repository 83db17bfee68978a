// The tangent stiffness K = -dF/dq of the cubic lattice's forces over the free unknowns
// q = (ux, uy, uz, tx, ty, tz) of every particle: engine/model/tangent.h in 3D, the exact
// derivative of kernels/bond_model_3d.h by dual numbers. A row couples particles up to two bonds
// apart (through sigma_m); K is symmetric for small kinematics, not for finite.
#pragma once

#include <functional>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/tangent.h"

namespace mpstopo {

// About the body's own state (displacement and rotation vector; the quaternions are not read).
template <class Real>
SparseTransposed assemble_tangent(const Body<Real, 3>& body, Kinematics kinematics, const DofMap<3>& dofs);

// The 6 x 6 diagonal blocks of K about the body's state, bond by bond without assembling K (the
// block-Jacobi part of the matrix-free solves): sink(p, block) once a particle, from parallel
// tasks, block[6 row + col], rows and columns ux, uy, uz, tx, ty, tz.
template <class Real>
void tangent_diagonal_blocks(const Body<Real, 3>& body, Kinematics kinematics,
                             const std::function<void(std::size_t, const double*)>& sink);

}  // namespace mpstopo
