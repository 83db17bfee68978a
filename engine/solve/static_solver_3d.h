// Static equilibrium of a body on the cubic lattice under its dead loads (engine/solve/static_solver.h
// in 3D, with the same settings and result): F_int(q) + F_ext = 0 on the free unknowns, to
// |residual| <= tolerance |external force|, torques weighed by 1 / l0.
//
// - "newton": Newton's method on the exact tangent (engine/model/tangent_3d.h), globalised by the
//   natural monotonicity test, with load increments that halve when one fails (finite kinematics);
//   small kinematics is linear and one step solves it. The step K dq = R is solved by a sparse
//   factorisation ("direct"; CHOLMOD for small kinematics, UMFPACK for finite), or ("matrix_free",
//   in double precision) without assembling K: conjugate gradients on the linear model's force
//   kernel (small kinematics), GMRES on central differences of the finite-kinematics forces
//   (finite), both preconditioned by the two-level preconditioner of the linear stiffness
//   (engine/solve/two_level_3d.h: block Jacobi and the six rigid modes of aggregates of 4 x 4 x 4
//   cells, 5 x 5 x 5 above about 5 000 aggregates, their coarse matrix factorised up to 30 000
//   unknowns and inverted by a V-cycle of smoothed aggregation above: multilevel for bodies of more
//   than 625 000 particles); a finite-kinematics step whose GMRES solve that preconditioner no
//   longer serves rebuilds it once about its iterate, from the tangent there, and solves again).
//   In single precision the Krylov solves run on the assembled tangent with its 6 x 6 diagonal
//   blocks. "auto": direct up to 3 000 free unknowns for small kinematics (30 000 for finite),
//   matrix-free above.
// - "dynamic_relaxation": symplectic Euler with Underwood's adaptive damping, as in 2D.
#pragma once

#include "engine/model/body_3d.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

template <class Real>
StaticResult solve_static(Body3<Real>& body, const StaticSettings& settings);

// |F_ext + F_int| over the free unknowns (torques / l0), and |F_ext|, of the last evaluation.
template <class Real>
double residual_norm(const Body3<Real>& body, double load_scale);
template <class Real>
double load_norm(const Body3<Real>& body);

}  // namespace mpstopo
