// The linear solve of a Newton step, K dq = R, with K the tangent at the Newton iterate, by the
// strategy [solver] linear_solver names (engine/solve/linear_solver.h): NewtonStep<Real, 2> on
// the square lattice, NewtonStep<Real, 3> on the cubic one. The Newton solve
// (engine/solve/static_solver.cpp) is one code over both; what a step does differs by lattice
// still (the preconditioners, the forcing terms, the fallbacks), each said with its class.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/tangent.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/linear_solver.h"
#include "engine/solve/multilevel_preconditioner.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {

template <class Real, int Dimension>
class NewtonStep;

// Both lattices' steps answer the same calls:
//   NewtonStep(body, kinematics, linear_solver, kernel, dofs), prepare(failure),
//   solve(rhs, x, target), set_stop(stop), krylov_iterations(), direct_fallbacks(),
//   setup_seconds().
// The square lattice's: a direct factorisation; or GMRES / conjugate gradients preconditioned by
// the multilevel preconditioner (engine/solve/multilevel_preconditioner.h) or block Jacobi, with
// a fallback to the factorisation after a failed Krylov solve.
template <class Real>
class NewtonStep<Real, 2> {
 public:
  // For the Newton solve of `body`, which it only reads: its products and probes run in work
  // columns of its own (engine/model/force_operator.h).
  NewtonStep(const Body<Real, 2>& body, Kinematics kinematics, LinearSolver choice, KernelPath kernel,
             const DofMap<2>& dofs);

  // At a new Newton iterate (the body's current state). False, with a reason, if the tangent cannot
  // be factorised (a mechanism).
  bool prepare(std::string& failure);
  // x = K^-1 rhs with K of the prepared iterate, accurate enough that |rhs - K x| <= target (a
  // Krylov solve stops there; the Newton tolerance in force units). The body's state may have
  // moved since prepare, as in a line search; K stays that of the prepared iterate.
  bool solve(Eigen::VectorXd rhs, Eigen::VectorXd& x, double target);

  // Polled by the Krylov solves: true ends a solve at once, failed (engine/solve/solve_budget.h).
  void set_stop(std::function<bool()> stop) { stop_ = std::move(stop); }

  long long krylov_iterations() const { return krylov_iterations_; }
  int direct_fallbacks() const { return fallbacks_; }
  // Wall time spent building preconditioners and factorisations, s: the setup of the solves.
  double setup_seconds() const { return setup_seconds_; }

 private:
  enum class Mode { direct, krylov_multilevel, krylov_jacobi };
  // The state K is the tangent at: the prepared iterate (finite kinematics), or null (the body's
  // own; the small model's K does not depend on the state).
  const kernels::StateView<Real>* iterate() const;
  bool factor_direct(std::string& failure);
  void apply_tangent(const Eigen::VectorXd& v, Eigen::VectorXd& out);
  void apply_linear(const Eigen::VectorXd& v, Eigen::VectorXd& out);
  bool build_multilevel_linear();
  // From the tangent at the prepared iterate (finite kinematics).
  bool build_multilevel_at_iterate();
  void apply_preconditioner(const Eigen::VectorXd& v, Eigen::VectorXd& out) const;

  const Body<Real, 2>& body_;
  ForceOperator<Real, 2> work_;
  Kinematics kinematics_;
  KernelPath kernel_;
  const DofMap<2>& dofs_;
  Mode mode_;
  SparseSolver direct_;
  bool direct_ready_ = false;               // the direct factors belong to the prepared iterate
  bool direct_ready_once_ = false;          // small kinematics: the constant K is factorised
  MultilevelPreconditioner<2> multilevel_;  // krylov_multilevel
  bool multilevel_ready_ = false;
  bool multilevel_of_iterate_ = false;  // built from the tangent of the prepared iterate
  bool multilevel_stale_ = false;       // rebuild at the next iterate
  int multilevel_baseline_ = -1;        // Krylov iterations of the first solve it served
  std::vector<float> jacobi_;           // inverted diagonal blocks (krylov_jacobi), 9 per particle
  SavedState<Real, 2> base_;            // the prepared iterate (finite kinematics)
  kernels::StateView<Real> base_view_;
  long long krylov_iterations_ = 0;
  int fallbacks_ = 0;
  double setup_seconds_ = 0;
  std::vector<int> torque_dofs_;  // the free rotations, weighed by 1 / l0 in the Newton norm
  std::function<bool()> stop_;
};

// The cubic lattice's (engine/solve/static_solver.h says when each is taken): a sparse
// factorisation; conjugate gradients (small kinematics) or GMRES on central differences of the
// finite-kinematics forces (finite), without assembling K, preconditioned by the multilevel
// preconditioner of the linear stiffness (engine/solve/multilevel_preconditioner.h), rebuilt
// about the iterate when it no longer serves; in single precision the Krylov solves on the
// assembled tangent with its diagonal blocks. No fallback to a factorisation yet (tried: a nearly
// incompressible cantilever of 5 460 particles under finite kinematics still failed after two).
template <class Real>
class NewtonStep<Real, 3> {
 public:
  NewtonStep(const Body<Real, 3>& body, Kinematics kinematics, LinearSolver choice, KernelPath kernel,
             const DofMap<3>& dofs);

  bool prepare(std::string& failure);
  // The Krylov tolerance is a forcing term chosen from the first right-hand side after prepare
  // (the Newton residual at the iterate, in the Newton norm) and `target`; the solves of the same
  // iterate (the line search's simplified corrections) keep it.
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x, double target);

  void set_stop(std::function<bool()> stop) { stop_ = std::move(stop); }
  long long krylov_iterations() const { return krylov_iterations_; }
  int direct_fallbacks() const { return 0; }
  double setup_seconds() const { return setup_seconds_; }

 private:
  enum class Method { direct, assembled_krylov, matrix_free };
  // K v of the linear model (small kinematics) from the force kernel, without assembling K.
  void apply_linear(const Eigen::VectorXd& v, Eigen::VectorXd& out);
  // K v about the prepared iterate under finite kinematics, by central differences of the forces.
  void apply_tangent(const Eigen::VectorXd& v, Eigen::VectorXd& out);
  // The preconditioner about the body's present state, from the tangent's products there.
  bool rebuild_about_state();
  // Lattice cells an aggregate side (engine/solve/newton_step.cpp).
  int block() const;

  const Body<Real, 3>& body_;
  const DofMap<3>& dofs_;
  Kinematics kinematics_;
  Method method_;
  std::optional<ForceOperator<Real, 3>> work_;  // the matrix-free products' columns
  SavedState<Real, 3> base_;                    // the prepared iterate (finite kinematics)
  MultilevelPreconditioner<3> linear_;
  bool prepared_ = false;
  MultilevelPreconditioner<3> at_state_;  // about an iterate, once the reference's fails
  bool use_state_ = false;
  long long iterate_ = 0, rebuilt_at_ = -1;
  bool stale_ = false;
  int baseline_ = -1;           // GMRES iterations of the first solve the present preconditioner served
  bool factored_once_ = false;  // small kinematics: the constant K is factorised
  double inner_ = 0;            // the Krylov tolerance of the prepared iterate
  std::vector<int> rotations_;  // the free rotations, weighed by 1 / l0 in the Newton norm
  bool inner_pending_ = true;
  SparseTransposed kt_;
  SparseSolver factor_;
  std::vector<int> same_particle_;
  std::vector<std::pair<int, Eigen::MatrixXd>> blocks_;
  KernelPath kernel_;
  long long krylov_iterations_ = 0;
  double setup_seconds_ = 0;
  std::function<bool()> stop_;
};

extern template class NewtonStep<float, 2>;
extern template class NewtonStep<double, 2>;
extern template class NewtonStep<float, 3>;
extern template class NewtonStep<double, 3>;

}  // namespace mpstopo
