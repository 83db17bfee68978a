// How the linear solve of a Newton step, K dq = R (K the tangent at the Newton iterate), is done
// (engine/solve/newton_step.h), as [solver] linear_solver says, on either lattice:
// - "direct": K assembled (engine/model/tangent.h) and factorised: CHOLMOD for small kinematics
//   (symmetric), UMFPACK for finite kinematics.
// - "matrix_free": Krylov solves preconditioned by the multilevel preconditioner
//   (engine/solve/multilevel_preconditioner.h) of the body's linear stiffness, without assembling K:
//   conjugate gradients with products of the linear model's force kernel for small kinematics;
//   GMRES on Jacobian-vector products of the force kernel (central differences: two force
//   evaluations) for finite kinematics. There the preconditioner is rebuilt from the tangent of the
//   current iterate (its probes are Jacobian-vector products too) when a solve needs twice the
//   iterations of the first it served, or fails. The cost of a solve grows linearly with the
//   particle count. A single-precision body whose float products do not serve (the lattice's
//   policy, engine/solve/solver_policy.h) solves on the assembled tangent instead.
// - "auto" (default): "direct" up to the lattice's limits of free unknowns (SolverPolicy), else
//   "matrix_free", whose failed steps fall back to "direct" where the policy allows.
// - "block_jacobi": the Krylov solves of "matrix_free" with the block-Jacobi preconditioner of the
//   tangent's diagonal blocks alone: the least memory, and iterations that grow with the body's
//   size (the baseline of the benchmarks).
#pragma once

namespace mpstopo {

enum class LinearSolver { automatic, direct, matrix_free, block_jacobi };

}  // namespace mpstopo
