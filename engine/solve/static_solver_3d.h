// Static equilibrium of a body on the cubic lattice under its dead loads (engine/solve/static_solver.h
// in 3D, with the same settings and result): F_int(q) + F_ext = 0 on the free unknowns, to
// |residual| <= tolerance |external force|, torques weighed by 1 / l0.
//
// - "newton": Newton's method on the exact tangent (engine/model/tangent_3d.h), globalised by the
//   natural monotonicity test, with load increments that halve when one fails (finite kinematics);
//   small kinematics is linear and one step solves it. The step K dq = R is solved by a sparse
//   factorisation ("direct"; CHOLMOD for small kinematics, UMFPACK for finite), or by a Krylov
//   method on the assembled tangent (conjugate gradients for small kinematics, GMRES for finite)
//   preconditioned by its 6 x 6 diagonal blocks ("matrix_free" here: the 3D multilevel
//   preconditioner does not exist yet). "auto" is direct up to 30 000 free unknowns.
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
