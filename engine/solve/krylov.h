// Krylov solvers for the static solves: restarted GMRES with right preconditioning (any
// operator) and preconditioned conjugate gradients (symmetric positive definite operators).
// Operators are callables out = A v, so the matrix need not exist (Jacobian-vector products
// of the force kernel).
#pragma once

#include <Eigen/Core>
#include <functional>

namespace mpstopo {

using LinearOperator = std::function<void(const Eigen::VectorXd& v, Eigen::VectorXd& out)>;

struct KrylovSettings {
  double relative_tolerance = 1e-3;  // |b - A x| <= tolerance |b|
  int max_iterations = 200;
  int restart = 40;  // GMRES
  // GMRES gives up when a whole restart cycle lowers the residual by less than this fraction: a
  // preconditioner that does not serve (a nearly incompressible body, say) is then found out in
  // one cycle instead of max_iterations.
  double stagnation = 0.1;
  // Conjugate gradients: the norm of the convergence test (|r| <= tolerance |b|), if set, so that a
  // caller's own norm can be the test's; the Euclidean norm otherwise.
  std::function<double(const Eigen::VectorXd&)> norm;
  // Polled every iteration: true ends the solve at once (a deadline passed, an interruption).
  std::function<bool()> stop;
};

struct KrylovResult {
  bool converged = false;
  bool stagnated = false;  // GMRES: a restart cycle made no progress
  bool stopped = false;    // `stop` returned true
  int iterations = 0;
  double relative_residual = 0;
  bool residual_is_true = false;  // |b - A x| / |b| evaluated, not the recurrence's estimate
};

// x holds the initial guess on entry (zero is fine) and the solution on return.
KrylovResult gmres(const LinearOperator& a, const LinearOperator& preconditioner, const Eigen::VectorXd& b,
                   Eigen::VectorXd& x, const KrylovSettings& settings);

// b is taken by value and becomes the residual: four vectors of the system's size in all (x,
// the residual, the search direction and one more), for the largest solves.
KrylovResult conjugate_gradients(const LinearOperator& a, const LinearOperator& preconditioner,
                                 Eigen::VectorXd b, Eigen::VectorXd& x, const KrylovSettings& settings);

}  // namespace mpstopo
