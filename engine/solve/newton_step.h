// The linear solve of a Newton step, K dq = R, with K the tangent at the Newton iterate, on either
// lattice, by the strategy [solver] linear_solver names (engine/solve/linear_solver.h). One state
// machine for both lattices; where they differ, the lattice's SolverPolicy says so and why
// (engine/solve/solver_policy.h).
//
// The modes a step runs in:
// - direct: K assembled (engine/model/tangent.h) and factorised, once for the linear model;
// - multilevel: conjugate gradients (small kinematics, products of the linear model's kernel) or
//   GMRES (finite kinematics, central differences of the kernel's forces about the iterate),
//   preconditioned by the multilevel preconditioner (engine/solve/multilevel_preconditioner.h) of
//   the linear stiffness, rebuilt from the tangent about an iterate once it serves badly (stale)
//   or fails; a step that still fails falls back to the direct solve where the policy allows it,
//   and after two such steps the rest of the solve is direct;
// - block_jacobi: the same Krylov solves preconditioned by the tangent's inverted diagonal blocks
//   alone;
// - assembled: a single-precision body's Krylov solves on the assembled tangent (in double), with
//   its diagonal blocks, where the policy says the kernel's float products do not serve.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/tangent.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/multilevel_preconditioner.h"
#include "engine/solve/solver_policy.h"
#include "engine/solve/sparse_solver.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

template <class Real, int Dimension>
class NewtonStep {
 public:
  // For the Newton solve of `body`, which it only reads: its products and probes run in work
  // columns of its own (engine/model/force_operator.h).
  // policy: the lattice's thresholds, as the scene may have changed them (solver_policy_for).
  NewtonStep(const Body<Real, Dimension>& body, Kinematics kinematics, LinearSolver choice, KernelPath kernel,
             const DofMap<Dimension>& dofs, const SolverPolicy& policy = solver_policy<Dimension>);

  // At a new Newton iterate (the body's current state). False, with a reason, if the tangent cannot
  // be factorised or the preconditioner built (a mechanism).
  bool prepare(std::string& failure);
  // x = K^-1 rhs with K of the prepared iterate, accurate enough that |rhs - K x| <= target (the
  // Newton tolerance in force units) for the linear model; an inexact Newton step (finite
  // kinematics) reduces the residual by the forcing term chosen from the first right-hand side
  // after prepare, which the solves of the same iterate (the line search's simplified corrections)
  // keep. The body's state may have moved since prepare, as in a line search; K stays that of the
  // prepared iterate.
  bool solve(Eigen::VectorXd rhs, Eigen::VectorXd& x, double target);

  // Pseudo-transient continuation (engine/solve/static_solver.cpp): the steps' matrix is
  // K + shift diag|K| from the next prepare() on, 0 for Newton's own. Only a direct step can
  // take it (the factorised matrix is assembled); takes_shift() says whether it does.
  void set_shift(double shift) { shift_ = shift; }
  bool takes_shift() const { return mode_ == Mode::direct; }

  // Polled by the Krylov solves: true ends a solve at once, failed (engine/solve/solve_budget.h).
  void set_stop(std::function<bool()> stop) { stop_ = std::move(stop); }

  long long krylov_iterations() const { return krylov_iterations_; }
  int direct_fallbacks() const { return fallbacks_; }
  // Wall time spent building preconditioners and factorisations, s: the setup of the solves.
  double setup_seconds() const { return setup_seconds_; }

 private:
  enum class Mode { direct, multilevel, block_jacobi, assembled };
  // The state K is the tangent at: the prepared iterate (finite kinematics), or null (the body's
  // own; the small model's K does not depend on the state).
  const StateViewOf<Real, Dimension>* iterate() const;
  bool factor_direct(std::string& failure);
  // K v of the linear model from the force kernel, without assembling K.
  void apply_linear(const Eigen::VectorXd& v, Eigen::VectorXd& out);
  // K v about the prepared iterate.
  void apply_tangent(const Eigen::VectorXd& v, Eigen::VectorXd& out);
  void apply_preconditioner(const Eigen::VectorXd& v, Eigen::VectorXd& out) const;
  bool build_multilevel_linear();
  // From the tangent at the prepared iterate (finite kinematics).
  bool build_multilevel_at_iterate();
  // The aggregates and coarse levels of the multilevel preconditioner of this body.
  MultilevelShape multilevel_shape() const;

  const Body<Real, Dimension>& body_;
  SolverPolicy policy_;
  Kinematics kinematics_;
  KernelPath kernel_;
  const DofMap<Dimension>& dofs_;
  Mode mode_ = Mode::direct;
  bool may_fall_back_ = false;                          // a failed multilevel step may be factorised
  std::optional<ForceOperator<Real, Dimension>> work_;  // the kernel products' columns
  SparseSolver direct_;
  bool direct_ready_ = false;       // the direct factors belong to the prepared iterate
  bool direct_ready_once_ = false;  // small kinematics: the constant K is factorised
  SparseTransposed assembled_;      // mode assembled: K of the prepared iterate
  MultilevelPreconditioner<Dimension> multilevel_;
  bool multilevel_ready_ = false;
  bool multilevel_of_iterate_ = false;  // built from the tangent of the prepared iterate
  bool multilevel_stale_ = false;       // rebuild at the next iterate
  int multilevel_baseline_ = -1;        // Krylov iterations of the first solve it served
  std::vector<float> jacobi_;           // inverted diagonal blocks (block_jacobi, assembled)
  SavedState<Real, Dimension> base_;    // the prepared iterate (finite kinematics)
  StateViewOf<Real, Dimension> base_view_;
  double shift_ = 0;    // of the direct steps' matrix (set_shift)
  double forcing_ = 0;  // the Krylov tolerance of the prepared iterate (finite kinematics)
  bool forcing_pending_ = true;
  std::vector<int> rotation_equations_;  // the free rotations, weighed by 1 / l0 in the Newton norm
  long long krylov_iterations_ = 0;
  int fallbacks_ = 0;
  double setup_seconds_ = 0;
  std::function<bool()> stop_;
};

extern template class NewtonStep<float, 2>;
extern template class NewtonStep<double, 2>;
extern template class NewtonStep<float, 3>;
extern template class NewtonStep<double, 3>;

}  // namespace mpstopo
