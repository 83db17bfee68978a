// Static equilibrium of a body of either lattice under its dead loads: find q with
// F_int(q) + F_ext = 0 on the free dofs, to |residual| <= tolerance * |external force|
// (engine/model/residual.h: torques weighed by 1 / l0).
//
// Methods ([solver] method):
// - "newton" (default): Newton's method on the exact tangent, globalised by the natural
//   monotonicity test. For small kinematics the model is linear and one step solves it. For
//   finite kinematics a warm start whose Newton steps fail continues from itself
//   (R(q) - (1 - t) R(q_warm) = 0 for t from 0 to 1; on the square lattice, where it was measured
//   to pay: engine/solve/solver_policy.h), then by pseudo-transient continuation from it (shifted
//   direct steps, (K + shift diag|K|) dq = R, the shift falling as the residual does), and failing
//   that, load increments from the reference that halve when one does not converge. In single precision a
//   solve whose corrections fall below float's resolution of the state has converged at working precision.
//   Independent of the lowest frequency. Its step K dq = R (engine/solve/newton_step.h) is
//   solved by a factorisation of the assembled tangent, or by Krylov solves on the kernel's
//   products with the multilevel preconditioner or block Jacobi (LinearSolver below says which
//   "auto" takes).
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
#include "engine/model/settings_schema.h"

namespace mpstopo {

enum class StaticMethod { newton, dynamic_relaxation };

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
enum class LinearSolver { automatic, direct, matrix_free, block_jacobi };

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
  LinearSolver linear_solver = LinearSolver::automatic;  // Newton's step solve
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
  // Newton: the pseudo-transient continuation's shifted steps from such a warm start.
  int pseudo_transient_steps = 0;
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

// The keys of [solver] that are these settings (engine/model/settings_schema.h; a scene's table
// adds the analysis and the precision: engine/io/scene_keys.h). validate throws InputError naming
// the key whose value is out of range; solve_static calls it first.
const SettingsSchema<StaticSettings>& static_settings_schema();
void validate(const StaticSettings& settings);

// The words a scene writes for them ("finite", "newton", "auto").
std::string word_of(Kinematics kinematics);
std::string word_of(StaticMethod method);
std::string word_of(LinearSolver solver);

template <class Real, int Dimension>
StaticResult solve_static(Body<Real, Dimension>& body, const StaticSettings& settings);

}  // namespace mpstopo
