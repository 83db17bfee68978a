// Static equilibrium of a body of either lattice under its dead loads: find q with
// F_int(q) + F_ext = 0 on the free dofs, to |residual| <= tolerance * |external force|
// (engine/model/residual.h: torques weighed by 1 / l0).
//
// Methods ([solver] method):
// - "newton" (default): Newton's method on the exact tangent, globalised by the natural
//   monotonicity test. For small kinematics the model is linear and one step solves it. For
//   finite kinematics a warm start whose Newton steps fail continues from itself
//   (R(q) - (1 - t) R(q_warm) = 0 for t from 0 to 1; on the square lattice, where it was measured
//   to pay: engine/solve/solver_policy.h), and failing that, load increments from the reference
//   that halve when one does not converge. In single precision a solve whose
//   corrections fall below float's resolution of the state has converged at working precision.
//   Independent of the lowest frequency. Its step K dq = R (engine/solve/newton_step.h) is
//   solved by a factorisation of the assembled tangent, or by Krylov solves on the kernel's
//   products with the multilevel preconditioner or block Jacobi (engine/solve/linear_solver.h
//   says which "auto" takes).
// - "dynamic_relaxation": the baseline. The explicit solver of section 3 with viscous damping
//   c = 2 omega, omega^2 the Rayleigh quotient -q.F_int(q) / q.M q of the current displacement
//   (which tends to the lowest mode's frequency as the solve settles), so the damping is close to
//   critical for the slowest mode without knowing it in advance (Underwood's adaptive DR).
//
// The solve starts from the body's current state (a warm start) and leaves the equilibrium in
// it, with its forces and sigma_m of that state evaluated.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/linear_solver.h"

namespace mpstopo {

enum class StaticMethod { newton, dynamic_relaxation };

// Where a static solve is, for a progress line: at each Newton iteration, or every 50 steps of
// dynamic relaxation.
struct SolveProgress {
  long long iterations = 0;  // so far
  double residual = 0;       // |residual| / |external force|
  double load_factor = 1;    // Newton: of the current load step
};

struct StaticSettings {
  Kinematics kinematics = Kinematics::finite;
  StaticMethod method = StaticMethod::newton;
  double tolerance = 1e-6;
  long long max_iterations = 1000000;
  double time_step_factor = 0.5;  // dynamic relaxation
  KernelPath kernel = KernelPath::simd;
  LinearSolver linear_solver = LinearSolver::automatic;  // Newton's step solve (engine/solve/linear_solver.h)
  // The lattice's thresholds a scene may change (engine/solve/solver_policy.h), -1 for the
  // lattice's own: "auto" factorises up to direct_limit free unknowns; the multilevel
  // preconditioner's aggregates are aggregate_block lattice cells a side; a Krylov solve stops
  // after krylov_limit iterations.
  int direct_limit = -1;
  int aggregate_block = -1;
  long long krylov_limit = -1;
  // A wall-clock bound of the solve, s (<= 0: none), and a flag that interrupts it when set (a
  // signal handler's, say; may be null). Either ends the solve within one iteration, not
  // converged, with the reason in `failure`.
  double max_seconds = 3600;
  const std::atomic<bool>* interrupt = nullptr;
  // Called as the solve goes (SolveProgress), if set. It must not touch the body.
  std::function<void(const SolveProgress&)> progress;
};

struct StaticResult {
  bool converged = false;
  long long iterations = 0;  // Newton iterations, or time steps of dynamic relaxation
  int load_steps = 0;        // Newton: accepted load increments (from the reference, when not 1)
  // Newton: steps of the continuation from a warm start whose own Newton steps did not converge.
  int continuation_steps = 0;
  double residual = 0;  // |residual| / |external force| at the end
  // Newton in float: converged with the correction below the float resolution of the state,
  // the residual above the tolerance (its floor in float, see static_solver.cpp).
  bool at_working_precision = false;
  long long krylov_iterations = 0;  // Newton: inner Krylov iterations, if any
  int direct_fallbacks = 0;         // Newton: Krylov steps that fell back to a factorisation
  double wall_seconds = 0;
  double setup_seconds = 0;  // Newton: of wall_seconds, building preconditioners and factorisations
  std::string failure;       // why it did not converge, if it did not
  bool interrupted = false;  // the interrupt flag ended it
};

struct SolverPolicy;  // engine/solve/solver_policy.h

// The lattice's SolverPolicy with the scene's changes of it.
template <int Dimension>
SolverPolicy solver_policy_for(const StaticSettings& settings);

template <class Real, int Dimension>
StaticResult solve_static(Body<Real, Dimension>& body, const StaticSettings& settings);

}  // namespace mpstopo
