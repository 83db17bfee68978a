#include "engine/solve/static_solver.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <type_traits>

#include "engine/model/force_evaluator.h"
#include "engine/model/residual.h"
#include "engine/model/support_check.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/newton_step.h"
#include "engine/solve/solve_budget.h"
#include "engine/solve/solver_policy.h"
#include "engine/solve/time_integration.h"

namespace mpstopo {
namespace {

// In single precision the residual has a floor that can lie above the tolerance: the state
// rounded to float carries forces of ~eps_f K u (measured: 1e-2 of the load on a steel cantilever,
// whose displacements are right to 1e-7). Once a Newton correction is below a few ulps of the
// state, float holds the state as well as it can: converged at working precision, with the
// residual reported as it is. Always false in double.
template <class Real, int Dimension>
bool below_float_resolution(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs,
                            const Eigen::VectorXd& correction) {
  if constexpr (std::is_same_v<Real, float>)
    return scaled_norm(body, dofs, correction, true) <=
           4 * std::numeric_limits<float>::epsilon() * state_max_norm(body, dofs);
  else
    return false;
}

// What a Newton solve drives to zero: load_scale x the external force plus the internal one,
// less `shift` times a fixed vector over the free dofs (the continuation from a warm start), if
// there is one. Its norm weighs torques by 1 / l0, as residual_norm does.
struct ResidualShift {
  const Eigen::VectorXd* vector = nullptr;
  double scale = 0;
};

template <class Real, int Dimension>
Eigen::VectorXd shifted_residual(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs,
                                 double load_scale, const ResidualShift& shift) {
  Eigen::VectorXd r = residual_vector(body, dofs, load_scale);
  if (shift.vector) r -= shift.scale * *shift.vector;
  return r;
}

template <class Real, int Dimension>
double shifted_residual_norm(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs,
                             double load_scale, const ResidualShift& shift) {
  if (!shift.vector) return residual_norm(body, load_scale);
  const Eigen::VectorXd r = shifted_residual(body, dofs, load_scale, shift);
  const double torque_weight = 1 / (body.spacing() * body.spacing());
  double sum = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    for (int dof = 0; dof < dofs.dofs; ++dof)
      if (const int e = dofs.at(q, dof); e >= 0) sum += r[e] * r[e] * (dof < Dimension ? 1.0 : torque_weight);
  return std::sqrt(sum);
}

// The forces of the body's state: under finite kinematics on the cubic lattice from the
// quaternions of its rotation vectors, which a static state does not carry (on the square lattice
// evaluate_forces finds the half angles itself).
template <class Real, int Dimension>
void evaluate_state(Body<Real, Dimension>& body, const StaticSettings& s) {
  if constexpr (Dimension == 3)
    if (s.kinematics == Kinematics::finite) evaluate_quaternions(body.particles, s.kernel);
  evaluate_forces(body, s.kinematics, s.kernel);
}

// Newton at one load factor from the current state. Returns true on convergence.
template <class Real, int Dimension>
bool newton_at(Body<Real, Dimension>& body, const StaticSettings& s, const SolveBudget& budget,
               const DofMap<Dimension>& dofs, NewtonStep<Real, Dimension>& step, double load_scale,
               double target, int max_iterations, long long& iterations, std::string& failure,
               bool& at_working_precision, const ResidualShift& shift = {}) {
  const bool linear = s.kinematics == Kinematics::small;
  SavedState<Real, Dimension> start;
  evaluate_state(body, s);
  double r = shifted_residual_norm(body, dofs, load_scale, shift);
  for (int it = 0; it < max_iterations; ++it) {
    if (s.progress) s.progress({iterations, target > 0 ? r * s.tolerance / target : r, load_scale});
    if (!std::isfinite(r)) {
      failure = "the state became non-finite";
      return false;
    }
    if (r <= target) return true;
    if (iterations >= s.max_iterations) {
      failure = "reached max_iterations (" + std::to_string(s.max_iterations) + ")";
      return false;
    }
    if (budget.exhausted()) {
      failure = budget.reason();
      return false;
    }
    ++iterations;
    if (!step.prepare(failure)) return false;
    Eigen::VectorXd dq;
    if (!step.solve(shifted_residual(body, dofs, load_scale, shift), dq, target)) {
      failure = budget.exhausted() ? budget.reason()
                                   : "the linear solve of the Newton step failed (a mechanism: a part that "
                                     "can move without resistance)";
      return false;
    }
    if (below_float_resolution(body, dofs, dq)) {
      at_working_precision = true;
      return true;
    }
    // The linear model needs no line search: its state moves by dq in place.
    if (linear) {
      const auto q = state_columns(body.particles);
      for (std::size_t p = 0; p < body.size(); ++p)
        for (int d = 0; d < dofs.dofs; ++d)
          if (const int e = dofs.at(p, d); e >= 0) (*q[std::size_t(d)])[p] += Real(dq[e]);
      evaluate_state(body, s);
      r = shifted_residual_norm(body, dofs, load_scale, shift);
      continue;
    }
    start.save(body.particles);
    // Globalisation by Deuflhard's natural monotonicity test: a step of length alpha is
    // accepted when the simplified Newton correction K^-1 R(q + alpha dq), with the same
    // tangent, is shorter than (1 - alpha/4) |dq|. The residual itself is a poor guide:
    // it is a small difference of large internal bond forces, so a step that lands close to the
    // solution can still raise it for one iteration.
    const double dq_norm = scaled_norm(body, dofs, dq);
    double alpha = 1;
    for (;;) {
      set_state(body.particles, dofs, start, dq, alpha);
      evaluate_state(body, s);
      const double trial = shifted_residual_norm(body, dofs, load_scale, shift);
      bool accept = std::isfinite(trial);
      if (accept && !linear && trial > target) {
        Eigen::VectorXd simplified;
        const bool solved = step.solve(shifted_residual(body, dofs, load_scale, shift), simplified, target);
        // In float, near the residual's floor the simplified correction is rounding noise of the
        // size of dq, and the test would reject every step: a trial whose own correction is below
        // float's resolution is converged at working precision.
        if (solved && below_float_resolution(body, dofs, simplified)) {
          at_working_precision = true;
          return true;
        }
        accept = solved && scaled_norm(body, dofs, simplified) <= (1 - alpha / 4) * dq_norm;
      }
      if (accept) {
        r = trial;
        break;
      }
      alpha *= 0.5;
      if (alpha < 1.0 / 64 || budget.exhausted()) {
        start.restore(body.particles);
        evaluate_state(body, s);
        failure = budget.exhausted()
                      ? budget.reason()
                      : "Newton's steps do not converge (the natural monotonicity test failed)";
        return false;
      }
    }
  }
  if (r <= target) return true;
  failure = "Newton did not converge in " + std::to_string(max_iterations) + " iterations";
  return false;
}

// Pseudo-transient continuation (Kelley and Keyes, SIAM J. Numer. Anal. 35, 1998) from the current
// state: whole steps (K + shift diag|K|) dq = R, the shift falling with the square of the
// residual's ratio, shift_k+1 = shift_k (|R_k+1| / |R_k|)^2 (the square measured faster than
// switched evolution relaxation's first power: 300 Newton iterations against 336 on the cubic
// cantilever of SolverPolicy::pseudo_transient_from_warm_start). Far from the equilibrium, where K
// is near singular or indefinite and Newton's step turns the whole body, a step is a damped one;
// near it the shift is gone, and newton_at finishes with Newton's own steps. A step that raises
// the residual tenfold is taken back and the shift raised tenfold. Direct steps only
// (NewtonStep::takes_shift); below a shift of 1e-8 they are Newton's.
template <class Real, int Dimension>
bool pseudo_transient_at(Body<Real, Dimension>& body, const StaticSettings& s, const SolveBudget& budget,
                         const DofMap<Dimension>& dofs, NewtonStep<Real, Dimension>& step, double first_shift,
                         double target, int max_iterations, long long& iterations, int& shifted_steps,
                         std::string& failure, bool& at_working_precision) {
  SavedState<Real, Dimension> start;
  evaluate_state(body, s);
  double r = residual_norm(body, 1.0), shift = first_shift;
  for (int it = 0; it < max_iterations && shift > 1e-8 && r > target; ++it) {
    if (iterations >= s.max_iterations || budget.exhausted()) break;
    ++iterations, ++shifted_steps;
    step.set_shift(shift);
    Eigen::VectorXd dq;
    if (!step.prepare(failure) || !step.solve(residual_vector(body, dofs, 1.0), dq, target)) break;
    start.save(body.particles);
    set_state(body.particles, dofs, start, dq, 1.0);
    evaluate_state(body, s);
    const double trial = residual_norm(body, 1.0);
    if (!std::isfinite(trial) || trial > 10 * r) {
      start.restore(body.particles);
      evaluate_state(body, s);
      shift *= 10;
      continue;
    }
    shift *= (trial / r) * (trial / r);
    r = trial;
  }
  step.set_shift(0);
  return newton_at(body, s, budget, dofs, step, 1.0, target, 25, iterations, failure, at_working_precision);
}

template <class Real, int Dimension>
StaticResult newton(Body<Real, Dimension>& body, const StaticSettings& s, const SolveBudget& budget) {
  StaticResult result;
  const auto dofs = DofMap<Dimension>::of(body.particles);
  const SolverPolicy policy = solver_policy_for<Dimension>(s);
  NewtonStep<Real, Dimension> step(body, s.kinematics, s.linear_solver, s.kernel, dofs, policy);
  step.set_stop([&budget] { return budget.exhausted(); });
  const double f_ext = load_norm(body);
  const int per_step = s.kinematics == Kinematics::small ? 4 : 25;
  std::string failure;
  // First the whole load from the current state (a warm start converges here).
  const auto try_step = [&](double scale) {
    return newton_at(body, s, budget, dofs, step, scale, s.tolerance * scale * f_ext, per_step,
                     result.iterations, failure, result.at_working_precision);
  };
  // The last accepted load increment's state (finite kinematics: saved once the increments start).
  SavedState<Real, Dimension> accepted, warm;
  // From the state saved in `accepted`, the path parameter t from 0 to 1 in steps that grow by
  // half after a success and halve after a failure (from the last accepted state), down to
  // `smallest`; solve(t) solves at t. Returns whether t reached 1; `steps` counts the successes.
  const auto step_to_one = [&](auto&& solve, double smallest, int& steps) {
    double done = 0, step_size = 0.25;
    while (done < 1) {
      const double next = std::min(1.0, done + step_size);
      if (solve(next)) {
        done = next;
        ++steps;
        accepted.save(body.particles);
        step_size *= 1.5;
      } else {
        accepted.restore(body.particles);
        step_size *= 0.5;
        if (step_size < smallest || result.iterations >= s.max_iterations || budget.exhausted()) break;
      }
    }
    return done >= 1;
  };
  const bool warm_start = s.kinematics == Kinematics::finite && state_max_norm(body, dofs) > 0;
  if (warm_start) warm.save(body.particles);
  if (try_step(1.0)) {
    result.load_steps = 1;
    result.converged = true;
  }
  if (!result.converged && warm_start && policy.continue_from_warm_start &&
      result.iterations < s.max_iterations && !budget.exhausted()) {
    // From a warm start whose Newton steps do not converge (a design whose last change left it
    // far from its new equilibrium, with a tangent close to singular: steps of the size of the
    // body, cut to nothing by the monotonicity test), a continuation from the warm start itself
    // rather than load steps from the reference: R(q) - (1 - t) R(q_warm) = 0 for t from 0, where
    // the warm start solves it, to 1, the equilibrium, in steps that halve when one fails.
    warm.restore(body.particles);
    evaluate_state(body, s);
    const Eigen::VectorXd warm_residual = residual_vector(body, dofs, 1.0);
    accepted.save(body.particles);
    const auto shifted = [&](double t) {
      const ResidualShift shift{&warm_residual, 1 - t};
      return newton_at(body, s, budget, dofs, step, 1.0, s.tolerance * f_ext, per_step, result.iterations,
                       failure, result.at_working_precision, shift);
    };
    result.converged = step_to_one(shifted, 1e-3, result.continuation_steps);
    if (result.converged) result.load_steps = 1;
  }
  if (!result.converged && warm_start && policy.pseudo_transient_from_warm_start && step.takes_shift() &&
      result.iterations < s.max_iterations && !budget.exhausted()) {
    // Still from the warm start, by pseudo-transient continuation (pseudo_transient_at).
    warm.restore(body.particles);
    result.converged = pseudo_transient_at(
        body, s, budget, dofs, step, policy.pseudo_transient_shift, s.tolerance * f_ext, 50,
        result.iterations, result.pseudo_transient_steps, failure, result.at_working_precision);
    if (result.converged) result.load_steps = 1;
  }
  if (!result.converged && s.kinematics == Kinematics::finite && result.iterations < s.max_iterations &&
      !budget.exhausted()) {
    // Load increments from the unloaded reference state, halved when one fails.
    for (Column<Real>* c : state_columns(body.particles)) c->assign(body.size(), Real(0));
    accepted.save(body.particles);
    result.converged = step_to_one(try_step, 1e-4, result.load_steps);
    if (!result.converged) evaluate_state(body, s);
  }
  if (!result.converged) result.failure = failure;
  result.krylov_iterations = step.krylov_iterations();
  result.direct_fallbacks = step.direct_fallbacks();
  result.setup_seconds = step.setup_seconds();
  result.residual = f_ext > 0 ? residual_norm(body, 1.0) / f_ext : residual_norm(body, 1.0);
  return result;
}

template <class Real, int Dimension>
StaticResult dynamic_relaxation(Body<Real, Dimension>& body, const StaticSettings& s,
                                const SolveBudget& budget) {
  StaticResult result;
  auto& p = body.particles;
  const std::size_t n = body.size();
  const double f_ext = load_norm(body);
  const double dt = s.time_step_factor * stable_time_step(body);
  const double m = body.mass(), inertia = body.spin_inertia();
  constexpr bool solid = Dimension == 3;
  if constexpr (solid)
    for (auto* c : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) c->assign(n, Real(0));
  else
    for (auto* c : {&p.vx, &p.vy, &p.omega}) c->assign(n, Real(0));
  // On the cubic lattice a run under finite kinematics turns the quaternions (the rotation it
  // integrates), from the rotation vectors at its start.
  if constexpr (solid)
    if (s.kinematics == Kinematics::finite) evaluate_quaternions(p, s.kernel);
  const auto q = state_columns(p);
  const auto f = force_columns(p);
  const long long check_every = 50;
  for (long long step = 0;; ++step) {
    evaluate_forces(body, s.kinematics, s.kernel);
    if (step % check_every == 0) {
      const double r = residual_norm(body, 1.0);
      result.residual = f_ext > 0 ? r / f_ext : r;
      if (s.progress) s.progress({step, result.residual, 1.0});
      if (!std::isfinite(r)) {
        result.failure = "the state became non-finite";
        break;
      }
      if (r <= s.tolerance * f_ext) {
        result.converged = true;
        break;
      }
    }
    if (step >= s.max_iterations) {
      result.failure = "reached max_iterations (" + std::to_string(s.max_iterations) + ")";
      break;
    }
    if (step % check_every == 0 && budget.exhausted()) {
      result.failure = budget.reason();
      break;
    }
    // Damping close to critical for the slowest mode: omega^2 from the Rayleigh quotient of the
    // current displacement, -q.F_int(q) / q.M q (under finite kinematics on the cubic lattice
    // with the rotation vectors of the quaternions).
    if constexpr (solid)
      if (s.kinematics == Kinematics::finite) rotation_vectors_from_quaternions(p);
    const double qkq = -deterministic_sum(n, [&](std::size_t i) {
      double sum = 0;
      for (std::size_t d = 0; d < q.size(); ++d) sum += double((*q[d])[i]) * (*f[d])[i];
      return sum;
    });
    const double qmq = deterministic_sum(n, [&](std::size_t i) {
      double translation = 0, rotation = 0;
      for (std::size_t d = 0; d < q.size(); ++d)
        (d < std::size_t(Dimension) ? translation : rotation) += double((*q[d])[i]) * (*q[d])[i];
      return m * translation + inertia * rotation;
    });
    const double omega = qmq > 0 && qkq > 0 ? std::sqrt(qkq / qmq) : 0;
    integrate_step(body, {dt, 2 * omega, 1.0, s.kernel}, s.kinematics);
    result.iterations = step + 1;
  }
  if constexpr (solid)
    if (s.kinematics == Kinematics::finite) rotation_vectors_from_quaternions(p);
  return result;
}

}  // namespace

template <class Real, int Dimension>
StaticResult solve_static(Body<Real, Dimension>& body, const StaticSettings& settings) {
  validate(settings);
  const auto start = std::chrono::steady_clock::now();
  StaticResult result;
  // A piece no support holds has no unique equilibrium.
  if (std::string why = unsupported_piece(body); !why.empty()) {
    evaluate_state(body, settings);
    const double f_ext = load_norm(body);
    result.residual = f_ext > 0 ? residual_norm(body, 1.0) / f_ext : 0;
    result.failure = std::move(why);
    return result;
  }
  const SolveBudget budget(settings.max_seconds, settings.interrupt);
  result = settings.method == StaticMethod::newton ? newton(body, settings, budget)
                                                   : dynamic_relaxation(body, settings, budget);
  result.interrupted = !result.converged && budget.interrupted();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

template <int Dimension>
SolverPolicy solver_policy_for(const StaticSettings& settings) {
  SolverPolicy policy = solver_policy<Dimension>;
  if (settings.direct_limit >= 0)
    policy.direct_below_small = policy.direct_below_finite = settings.direct_limit;
  if (settings.aggregate_block > 0)
    policy.aggregate_block = policy.large_aggregate_block = settings.aggregate_block;
  if (settings.krylov_limit > 0)
    policy.krylov_limit = policy.gmres_limit = int(std::min<long long>(settings.krylov_limit, 1 << 30));
  return policy;
}

template SolverPolicy solver_policy_for<2>(const StaticSettings&);
template SolverPolicy solver_policy_for<3>(const StaticSettings&);
template StaticResult solve_static(Body<float, 2>&, const StaticSettings&);
template StaticResult solve_static(Body<double, 2>&, const StaticSettings&);
template StaticResult solve_static(Body<float, 3>&, const StaticSettings&);
template StaticResult solve_static(Body<double, 3>&, const StaticSettings&);

}  // namespace mpstopo
