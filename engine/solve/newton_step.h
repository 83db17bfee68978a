// The linear solve of a Newton step, K dq = R, with K the tangent at the Newton iterate, by the
// strategy [solver] linear_solver names (engine/solve/linear_solver.h).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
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

template <class Real>
class NewtonStep {
 public:
  // For the Newton solve of `body`, which it only reads: its products and probes run in work
  // columns of its own (engine/model/force_operator.h).
  NewtonStep(const Body<Real>& body, Kinematics kinematics, LinearSolver choice, KernelPath kernel,
             const DofMap& dofs);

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

  const Body<Real>& body_;
  ForceOperator<Real> work_;
  Kinematics kinematics_;
  KernelPath kernel_;
  const DofMap& dofs_;
  Mode mode_;
  SparseSolver direct_;
  bool direct_ready_ = false;            // the direct factors belong to the prepared iterate
  bool direct_ready_once_ = false;       // small kinematics: the constant K is factorised
  MultilevelPreconditioner multilevel_;  // krylov_multilevel
  bool multilevel_ready_ = false;
  bool multilevel_of_iterate_ = false;  // built from the tangent of the prepared iterate
  bool multilevel_stale_ = false;       // rebuild at the next iterate
  int multilevel_baseline_ = -1;        // Krylov iterations of the first solve it served
  std::vector<float> jacobi_;           // inverted diagonal blocks (krylov_jacobi), 9 per particle
  SavedState<Real> base_;               // the prepared iterate (finite kinematics)
  kernels::StateView<Real> base_view_;
  long long krylov_iterations_ = 0;
  int fallbacks_ = 0;
  double setup_seconds_ = 0;
  std::vector<int> torque_dofs_;  // the free rotations, weighed by 1 / l0 in the Newton norm
  std::function<bool()> stop_;
};

extern template class NewtonStep<float>;
extern template class NewtonStep<double>;

}  // namespace mpstopo
