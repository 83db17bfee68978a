// How the linear solve of a Newton step, K dq = R (K the tangent at the Newton iterate), is done
// (engine/solve/newton_step.h), as [solver] linear_solver says:
// - "direct": K assembled (engine/model/tangent.h) and factorised: CHOLMOD for small kinematics
//   (symmetric), UMFPACK for finite kinematics.
// - "auto" (default): "direct" for finite kinematics on a body of at most 3 000 free dofs, else
//   Krylov solves preconditioned by the multilevel preconditioner
//   (engine/solve/multilevel_preconditioner.h) of the body's linear stiffness: conjugate gradients with
//   products of the linear model's force kernel for small kinematics; GMRES on Jacobian-vector
//   products of the force kernel (central differences: two force evaluations, no assembly) for
//   finite kinematics. There the preconditioner is rebuilt from the tangent of the current iterate
//   (its probes are Jacobian-vector products too) when a solve needs twice the iterations of the
//   first it served, or fails; a step that still fails falls back to "direct". The cost of a
//   solve grows linearly with the particle count.
// - "matrix_free": the Krylov solve (conjugate gradients for small kinematics, GMRES for finite)
//   with the block-Jacobi preconditioner of the tangent's diagonal blocks alone: the least memory,
//   and iterations that grow with the body's size (the baseline of the benchmarks).
#pragma once

namespace mpstopo {

enum class LinearSolver { automatic, direct, matrix_free };

}  // namespace mpstopo
