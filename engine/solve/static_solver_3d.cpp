#include "engine/solve/static_solver_3d.h"

#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <memory>

#include "engine/model/force_evaluator_3d.h"
#include "engine/model/residual.h"
#include "engine/model/tangent_3d.h"
#include "engine/solve/frequencies_3d.h"
#include "engine/solve/krylov.h"
#include "engine/solve/solve_budget.h"
#include "engine/solve/solver_keys.h"
#include "engine/solve/sparse_solver.h"
#include "engine/solve/time_integration_3d.h"

namespace mpstopo {

template <class Real>
double residual_norm(const Body3<Real>& body, double load_scale) {
  const auto& p = body.particles;
  const double inv_l0 = 1 / body.spacing();
  return std::sqrt(deterministic_sum(body.size(), [&](std::size_t q) {
    const double r[6] = {load_scale * p.load_x[q] + p.fx[q],
                         load_scale * p.load_y[q] + p.fy[q],
                         load_scale * p.load_z[q] + p.fz[q],
                         p.mx[q] * inv_l0,
                         p.my[q] * inv_l0,
                         p.mz[q] * inv_l0};
    double s = 0;
    for (int d = 0; d < 6; ++d)
      if (!p.is_fixed(q, d)) s += r[d] * r[d];
    return s;
  }));
}

template <class Real>
double load_norm(const Body3<Real>& body) {
  const auto& p = body.particles;
  return std::sqrt(deterministic_sum(body.size(), [&](std::size_t q) {
    return double(p.load_x[q]) * p.load_x[q] + double(p.load_y[q]) * p.load_y[q] +
           double(p.load_z[q]) * p.load_z[q];
  }));
}

namespace {

template <class Real>
struct Unknowns {  // the six state columns a solve changes, in dof order
  Column<Real>* q[6];
  explicit Unknowns(Particles3<Real>& p) : q{&p.ux, &p.uy, &p.uz, &p.tx, &p.ty, &p.tz} {}
};

template <class Real>
void evaluate(Body3<Real>& body, const StaticSettings& s) {
  if (s.kinematics == Kinematics::finite) evaluate_quaternions(body.particles, s.kernel);
  evaluate_forces(body, s.kinematics, s.kernel);
}

template <class Real>
Eigen::VectorXd residual_vector(const Body3<Real>& body, const DofMap3& dofs, double load_scale) {
  const auto& p = body.particles;
  Eigen::VectorXd r(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const double v[6] = {load_scale * p.load_x[q] + p.fx[q],
                         load_scale * p.load_y[q] + p.fy[q],
                         load_scale * p.load_z[q] + p.fz[q],
                         p.mx[q],
                         p.my[q],
                         p.mz[q]};
    for (int d = 0; d < 6; ++d)
      if (const int e = dofs.at(q, d); e >= 0) r[e] = v[d];
  }
  return r;
}

// |dq| with rotations scaled by l0.
template <class Real>
double scaled_norm(const Body3<Real>& body, const DofMap3& dofs, const Eigen::VectorXd& dq) {
  double sum = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    for (int d = 0; d < 6; ++d)
      if (const int e = dofs.at(q, d); e >= 0) {
        const double v = d < 3 ? dq[e] : dq[e] * body.spacing();
        sum += v * v;
      }
  return std::sqrt(sum);
}

template <class Real>
void add_to_state(Body3<Real>& body, const DofMap3& dofs, const std::vector<Column<Real>>& from,
                  const Eigen::VectorXd& dq, double alpha) {
  Unknowns<Real> u(body.particles);
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      for (int d = 0; d < 6; ++d) {
        const int e = dofs.at(q, d);
        (*u.q[d])[q] = Real(from[std::size_t(d)][q] + (e >= 0 ? alpha * dq[e] : 0.0));
      }
  });
}

template <class Real>
std::vector<Column<Real>> save(Particles3<Real>& p) {
  Unknowns<Real> u(p);
  std::vector<Column<Real>> out;
  for (auto* c : u.q) out.push_back(*c);
  return out;
}

template <class Real>
void restore(Particles3<Real>& p, const std::vector<Column<Real>>& saved) {
  Unknowns<Real> u(p);
  for (int d = 0; d < 6; ++d) *u.q[d] = saved[std::size_t(d)];
}

// The step K dq = r, by a factorisation or a Krylov method on the assembled K.
class StepSolver {
 public:
  StepSolver(LinearSolver choice, Kinematics kinematics, int unknowns)
      : symmetric_(kinematics == Kinematics::small),
        direct_(choice == LinearSolver::direct || (choice == LinearSolver::automatic && unknowns <= 30000)) {}

  bool prepare(SparseTransposed kt) {
    kt_ = std::move(kt);
    if (direct_) return factor_.factor(kt_, symmetric_);
    // Block Jacobi: the inverse of each particle's free diagonal block (equations are numbered
    // particle by particle, so a particle's equations are consecutive).
    blocks_.clear();
    const int n = int(kt_.rows());
    for (int first = 0; first < n;) {
      int size = 1;
      while (first + size < n && size < 6 &&
             same_particle_[std::size_t(first + size)] == same_particle_[std::size_t(first)])
        ++size;
      Eigen::MatrixXd b(size, size);
      for (int r = 0; r < size; ++r)
        for (int c = 0; c < size; ++c) b(r, c) = kt_.coeff(first + c, first + r);
      blocks_.push_back({first, b.inverse()});
      first += size;
    }
    return true;
  }
  void set_particles(const DofMap3& dofs) {
    same_particle_.assign(std::size_t(dofs.count), 0);
    for (std::size_t e = 0; e < dofs.equation.size(); ++e)
      if (dofs.equation[e] >= 0) same_particle_[std::size_t(dofs.equation[e])] = int(e / 6);
  }
  bool solve(const Eigen::VectorXd& r, Eigen::VectorXd& dq, double relative_tolerance,
             const std::function<bool()>& stop) {
    if (direct_) return factor_.solve(r, dq);
    const LinearOperator a = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
      out = kt_.transpose() * v;
    };
    const LinearOperator m = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
      out.resize(v.size());
      for (const auto& [first, inverse] : blocks_)
        out.segment(first, inverse.rows()) = inverse * v.segment(first, inverse.rows());
    };
    KrylovSettings k;
    k.relative_tolerance = relative_tolerance;
    k.max_iterations = 20000;
    k.stop = stop;
    dq = Eigen::VectorXd::Zero(r.size());
    const KrylovResult result = symmetric_ ? conjugate_gradients(a, m, r, dq, k) : gmres(a, m, r, dq, k);
    krylov_iterations += result.iterations;
    return result.converged && dq.allFinite();
  }
  long long krylov_iterations = 0;

 private:
  bool symmetric_, direct_;
  SparseTransposed kt_;
  SparseSolver factor_;
  std::vector<int> same_particle_;
  std::vector<std::pair<int, Eigen::MatrixXd>> blocks_;
};

template <class Real>
bool newton_at(Body3<Real>& body, const StaticSettings& s, const SolveBudget& budget, const DofMap3& dofs,
               StepSolver& step, double load_scale, double target, int max_iterations, StaticResult& result,
               double& setup) {
  const bool linear = s.kinematics == Kinematics::small;
  evaluate(body, s);
  double r = residual_norm(body, load_scale);
  bool factored = false;
  const auto stop = [&budget] { return budget.exhausted(); };
  for (int it = 0; it < max_iterations; ++it) {
    if (s.progress) s.progress({result.iterations, target > 0 ? r * s.tolerance / target : r, load_scale});
    if (!std::isfinite(r)) {
      result.failure = "the state became non-finite";
      return false;
    }
    if (r <= target) return true;
    if (result.iterations >= s.max_iterations) {
      result.failure = "reached max_iterations (" + std::to_string(s.max_iterations) + ")";
      return false;
    }
    if (budget.exhausted()) {
      result.failure = budget.reason();
      return false;
    }
    ++result.iterations;
    // The linear model's tangent is constant: one factorisation serves every correction.
    if (!linear || !factored) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!step.prepare(assemble_tangent(body, s.kinematics, dofs))) {
        result.failure = "the tangent is singular (a part that can move without resistance)";
        return false;
      }
      setup += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      factored = true;
    }
    const double inner = std::min(1e-2, 0.1 * target / std::max(r, 1e-300));
    Eigen::VectorXd dq;
    if (!step.solve(residual_vector(body, dofs, load_scale), dq, inner, stop)) {
      result.failure = budget.exhausted() ? budget.reason()
                                          : "the linear solve of the Newton step failed (a mechanism: a part "
                                            "that can move without resistance)";
      return false;
    }
    const auto start = save(body.particles);
    if (linear) {
      add_to_state(body, dofs, start, dq, 1.0);
      evaluate(body, s);
      r = residual_norm(body, load_scale);
      continue;
    }
    // Deuflhard's natural monotonicity test, as in 2D (engine/solve/static_solver.cpp).
    const double dq_norm = scaled_norm(body, dofs, dq);
    double alpha = 1;
    for (;;) {
      add_to_state(body, dofs, start, dq, alpha);
      evaluate(body, s);
      const double trial = residual_norm(body, load_scale);
      bool accept = std::isfinite(trial);
      if (accept && trial > target) {
        Eigen::VectorXd simplified;
        accept = step.solve(residual_vector(body, dofs, load_scale), simplified, inner, stop) &&
                 scaled_norm(body, dofs, simplified) <= (1 - alpha / 4) * dq_norm;
      }
      if (accept) {
        r = trial;
        break;
      }
      alpha *= 0.5;
      if (alpha < 1.0 / 64 || budget.exhausted()) {
        restore(body.particles, start);
        evaluate(body, s);
        result.failure = budget.exhausted()
                             ? budget.reason()
                             : "Newton's steps do not converge (the natural monotonicity test failed)";
        return false;
      }
    }
  }
  if (r <= target) return true;
  result.failure = "Newton did not converge in " + std::to_string(max_iterations) + " iterations";
  return false;
}

template <class Real>
StaticResult newton(Body3<Real>& body, const StaticSettings& s, const SolveBudget& budget) {
  StaticResult result;
  const DofMap3 dofs = DofMap3::of(body.particles);
  StepSolver step(s.linear_solver, s.kinematics, dofs.count);
  step.set_particles(dofs);
  const double f_ext = load_norm(body);
  const int per_step = s.kinematics == Kinematics::small ? 4 : 25;
  double setup = 0;
  const auto try_step = [&](double scale) {
    return newton_at(body, s, budget, dofs, step, scale, s.tolerance * scale * f_ext, per_step, result,
                     setup);
  };
  if (try_step(1.0)) {
    result.converged = true;
    result.load_steps = 1;
  } else if (s.kinematics == Kinematics::finite && result.iterations < s.max_iterations &&
             !budget.exhausted()) {
    // Load increments from the reference state, growing by half after a success and halving after
    // a failure.
    for (auto* c : Unknowns<Real>(body.particles).q) c->assign(body.size(), Real(0));
    auto accepted = save(body.particles);
    double done = 0, size = 0.25;
    while (done < 1) {
      const double next = std::min(1.0, done + size);
      if (try_step(next)) {
        done = next;
        ++result.load_steps;
        accepted = save(body.particles);
        size *= 1.5;
      } else {
        restore(body.particles, accepted);
        size *= 0.5;
        if (size < 1e-4 || result.iterations >= s.max_iterations || budget.exhausted()) break;
      }
    }
    result.converged = done >= 1;
    if (result.converged) result.failure.clear();
    evaluate(body, s);
  }
  result.krylov_iterations = step.krylov_iterations;
  result.setup_seconds = setup;
  result.residual = f_ext > 0 ? residual_norm(body, 1.0) / f_ext : residual_norm(body, 1.0);
  return result;
}

template <class Real>
StaticResult dynamic_relaxation(Body3<Real>& body, const StaticSettings& s, const SolveBudget& budget) {
  StaticResult result;
  auto& p = body.particles;
  const std::size_t n = body.size();
  const double f_ext = load_norm(body);
  const double dt = s.time_step_factor * stable_time_step(body);
  const double m = body.mass(), inertia = body.spin_inertia();
  for (auto* c : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) c->assign(n, Real(0));
  if (s.kinematics == Kinematics::finite) evaluate_quaternions(p, s.kernel);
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
    // Finite kinematics' rotation vectors are the quaternions' (for the Rayleigh quotient).
    if (s.kinematics == Kinematics::finite) rotation_vectors_from_quaternions(p);
    const double qkq = -deterministic_sum(n, [&](std::size_t q) {
      return double(p.ux[q]) * p.fx[q] + double(p.uy[q]) * p.fy[q] + double(p.uz[q]) * p.fz[q] +
             double(p.tx[q]) * p.mx[q] + double(p.ty[q]) * p.my[q] + double(p.tz[q]) * p.mz[q];
    });
    const double qmq = deterministic_sum(n, [&](std::size_t q) {
      return m * (double(p.ux[q]) * p.ux[q] + double(p.uy[q]) * p.uy[q] + double(p.uz[q]) * p.uz[q]) +
             inertia * (double(p.tx[q]) * p.tx[q] + double(p.ty[q]) * p.ty[q] + double(p.tz[q]) * p.tz[q]);
    });
    const double omega = qmq > 0 && qkq > 0 ? std::sqrt(qkq / qmq) : 0;
    integrate_step(body, {dt, 2 * omega, 1.0, s.kernel}, s.kinematics);
    result.iterations = step + 1;
  }
  if (s.kinematics == Kinematics::finite) rotation_vectors_from_quaternions(p);
  return result;
}

}  // namespace

template <class Real>
StaticResult solve_static(Body3<Real>& body, const StaticSettings& settings) {
  validate(settings);
  const auto start = std::chrono::steady_clock::now();
  const SolveBudget budget(settings.max_seconds, settings.interrupt);
  StaticResult result = settings.method == StaticMethod::newton ? newton(body, settings, budget)
                                                                : dynamic_relaxation(body, settings, budget);
  result.interrupted = !result.converged && budget.interrupted();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

template StaticResult solve_static(Body3<float>&, const StaticSettings&);
template StaticResult solve_static(Body3<double>&, const StaticSettings&);
template double residual_norm(const Body3<float>&, double);
template double residual_norm(const Body3<double>&, double);
template double load_norm(const Body3<float>&);
template double load_norm(const Body3<double>&);

}  // namespace mpstopo
