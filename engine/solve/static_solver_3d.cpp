#include "engine/solve/static_solver_3d.h"

#include <Eigen/LU>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <type_traits>

#include "engine/model/force_evaluator_3d.h"
#include "engine/model/residual.h"
#include "engine/model/simd_dispatch.h"
#include "engine/model/tangent_3d.h"
#include "engine/solve/frequencies_3d.h"
#include "engine/solve/krylov.h"
#include "engine/solve/solve_budget.h"
#include "engine/solve/solver_keys.h"
#include "engine/solve/sparse_solver.h"
#include "engine/solve/time_integration_3d.h"
#include "engine/solve/two_level_3d.h"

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

// A state of its own over a body's particles and the forces of it: base + h v on the free
// unknowns (base six columns ux .. tz, or zero), its quaternions, and the force kernel's two
// passes, with the body's bonds. What the matrix-free products below evaluate.
template <class Real>
class WorkState3 {
 public:
  // The quaternion columns only for finite kinematics: the largest solves are linear.
  WorkState3(const Body3<Real>& body, const DofMap3& dofs, KernelPath kernel, Kinematics kinematics)
      : body_(body), dofs_(dofs), kernel_(kernel) {
    for (auto* c : {&ux, &uy, &uz, &tx, &ty, &tz, &sigma, &fx, &fy, &fz, &mx, &my, &mz})
      c->assign(body.size(), Real(0));
    if (kinematics == Kinematics::finite)
      for (auto* c : {&qw, &qx, &qy, &qz}) c->assign(body.size(), Real(0));
  }

  // The forces at (base, or zero if null) + h v, under the kinematics it was made for.
  void evaluate(const Eigen::VectorXd& v, double h, const std::array<Column<Real>, 6>* base,
                Kinematics kinematics) {
    const bool from_base = base != nullptr;
    Column<Real>* to[6] = {&ux, &uy, &uz, &tx, &ty, &tz};
    for_each_chunk(body_.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t q = begin; q < end; ++q)
        for (int d = 0; d < 6; ++d) {
          const int e = dofs_.at(q, d);
          (*to[d])[q] =
              Real((from_base ? double((*base)[std::size_t(d)][q]) : 0.0) + (e >= 0 ? h * v[e] : 0.0));
        }
    });
    if (kinematics == Kinematics::finite) {
      const auto& table = kernel_table<Real>(kernel_);
      for_each_chunk(body_.size(), [&](std::size_t begin, std::size_t end) {
        table.quaternions(tx.data(), ty.data(), tz.data(), begin, end, qw.data(), qx.data(), qy.data(),
                          qz.data());
      });
    }
    const kernels::StateView3<Real> state{ux.data(), uy.data(), uz.data(), tx.data(), ty.data(),
                                          tz.data(), qw.data(), qx.data(), qy.data(), qz.data()};
    evaluate_forces(body_, kinematics, state,
                    {sigma.data(), fx.data(), fy.data(), fz.data(), mx.data(), my.data(), mz.data()},
                    kernel_);
  }

  // out += scale x the forces on the free unknowns.
  void add_forces(Eigen::VectorXd& out, double scale) const {
    const Column<Real>* f[6] = {&fx, &fy, &fz, &mx, &my, &mz};
    for_each_chunk(body_.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t q = begin; q < end; ++q)
        for (int d = 0; d < 6; ++d)
          if (const int e = dofs_.at(q, d); e >= 0) out[e] += scale * double((*f[d])[q]);
    });
  }

 private:
  const Body3<Real>& body_;
  const DofMap3& dofs_;
  KernelPath kernel_;
  Column<Real> ux, uy, uz, tx, ty, tz, qw, qx, qy, qz, sigma, fx, fy, fz, mx, my, mz;
};

// K v = -F(v) of the linear model (small kinematics): the linear stiffness without assembling it.
template <class Real>
class LinearStiffness3 {
 public:
  LinearStiffness3(const Body3<Real>& body, const DofMap3& dofs, KernelPath kernel)
      : dofs_(dofs), work_(body, dofs, kernel, Kinematics::small) {}
  void operator()(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    work_.evaluate(v, 1.0, nullptr, Kinematics::small);
    out.setZero(dofs_.count);
    work_.add_forces(out, -1.0);
  }

 private:
  const DofMap3& dofs_;
  WorkState3<Real> work_;
};

// K v at the body's current state under finite kinematics, by central differences of the kernel's
// forces, -(F(q + h v) - F(q - h v)) / 2h: the tangent without assembling it. h moves the largest
// unknown of v by 1e-6 l0 (a rotation by 1e-6 rad): the truncation error (h^2) and the
// cancellation (1e-16 |F| / h) are both far below the Krylov tolerance.
template <class Real>
class TangentProducts3 {
 public:
  TangentProducts3(const Body3<Real>& body, const DofMap3& dofs, KernelPath kernel)
      : body_(body), dofs_(dofs), work_(body, dofs, kernel, Kinematics::finite) {
    hold();
  }
  // The products from now on are the tangent's about the body's present state, as a factorisation
  // of it would be, whatever the body's state when they are taken: the natural monotonicity test's
  // simplified steps are then J(x_k)^-1 F(x_trial), as with the direct solve. (Taken about the
  // trial state instead, the test rejected steps the direct solve's accepted: a cantilever at
  // PL^2/EI = 3 took 125 Newton iterations over 15 load steps where it now takes 17 in one.)
  void hold() {
    const auto& p = body_.particles;
    const Column<Real>* from[6] = {&p.ux, &p.uy, &p.uz, &p.tx, &p.ty, &p.tz};
    for (std::size_t d = 0; d < 6; ++d) state_[d] = *from[d];
  }
  void operator()(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    const double l0 = body_.spacing();
    double largest = 0;
    for (std::size_t p = 0; p < body_.size(); ++p)
      for (int d = 0; d < 6; ++d)
        if (const int e = dofs_.at(p, d); e >= 0)
          largest = std::max(largest, std::abs(v[e]) * (d < 3 ? 1.0 : l0));
    out.setZero(dofs_.count);
    if (!(largest > 0)) return;
    const double h = 1e-6 * l0 / largest;
    work_.evaluate(v, h, &state_, Kinematics::finite);
    work_.add_forces(out, -0.5 / h);
    work_.evaluate(v, -h, &state_, Kinematics::finite);
    work_.add_forces(out, 0.5 / h);
  }

 private:
  const Body3<Real>& body_;
  const DofMap3& dofs_;
  WorkState3<Real> work_;
  std::array<Column<Real>, 6> state_;  // ux, uy, uz, tx, ty, tz of the iterate
};

// How the step K dq = r is solved (engine/solve/static_solver_3d.h).
enum class StepMethod { direct, assembled_krylov, matrix_free };

template <class Real>
StepMethod step_method(LinearSolver choice, Kinematics kinematics, int unknowns) {
  // The matrix-free products need double precision: in float they would floor the Krylov
  // residual near float's resolution (and the finite differences lose their digits); the
  // assembled tangent then.
  const bool matrix_free = std::is_same_v<Real, double>;
  if (choice == LinearSolver::direct) return StepMethod::direct;
  if (choice == LinearSolver::automatic) {
    // Measured on the scenes of scenes/3d: the torsion bar's 19 000 unknowns took 2.9 s and
    // 0.64 GB directly, 0.2 s and 0.03 GB matrix-free; below 3 000 the factorisation is as quick.
    // Finite kinematics: its LU is quick below 30 000, where GMRES needs many iterations a step.
    if (unknowns <= (kinematics == Kinematics::small ? 3000 : 30000)) return StepMethod::direct;
  }
  return matrix_free ? StepMethod::matrix_free : StepMethod::assembled_krylov;
}

// The step K dq = r: a factorisation, a Krylov method on the assembled K with block Jacobi, or
// conjugate gradients on the force kernel's products with the two-level preconditioner.
template <class Real>
class StepSolver {
 public:
  StepSolver(const Body3<Real>& body, const DofMap3& dofs, const StaticSettings& s)
      : body_(body),
        dofs_(dofs),
        kinematics_(s.kinematics),
        method_(step_method<Real>(s.linear_solver, s.kinematics, dofs.count)) {
    // The work columns of the matrix-free products, only for the solves that use them: the
    // linear stiffness's for the preconditioner (and the small-kinematics operator), the
    // tangent's for finite kinematics.
    if (method_ == StepMethod::matrix_free) {
      stiffness_.emplace(body, dofs, s.kernel);
      if (kinematics_ == Kinematics::finite) tangent_.emplace(body, dofs, s.kernel);
    }
    same_particle_.assign(std::size_t(dofs.count), 0);
    for (std::size_t e = 0; e < dofs.equation.size(); ++e)
      if (dofs.equation[e] >= 0) same_particle_[std::size_t(dofs.equation[e])] = int(e / 6);
  }

  StepMethod method() const { return method_; }

  // About the body's current state; the linear model's (small kinematics) once is enough.
  bool prepare() {
    if (method_ == StepMethod::matrix_free) {
      // The linear stiffness's preconditioner, once; under finite kinematics the tangent's
      // products about this iterate, and the preconditioner rebuilt about it if solve() found the
      // last one stale (a failed solve rebuilds at once).
      ++iterate_;
      if (tangent_) tangent_->hold();
      if (tangent_ && stale_) rebuild_about_state();
      if (!prepared_)
        prepared_ = two_level_.build(
            body_, dofs_, block(),
            [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { (*stiffness_)(v, out); });
      return prepared_;
    }
    kt_ = assemble_tangent(body_, kinematics_, dofs_);
    if (method_ == StepMethod::direct) return factor_.factor(kt_, kinematics_ == Kinematics::small);
    // Block Jacobi: each particle's free diagonal block inverted (its equations are consecutive).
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

  bool solve(const Eigen::VectorXd& r, Eigen::VectorXd& dq, double relative_tolerance,
             const std::function<bool()>& stop) {
    if (method_ == StepMethod::direct) return factor_.solve(r, dq);
    LinearOperator a, m;
    if (method_ == StepMethod::matrix_free) {
      // Finite kinematics: products of the tangent at the iterate, preconditioned by the linear
      // stiffness's two-level preconditioner (the reference's: built once).
      if (kinematics_ == Kinematics::small)
        a = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { (*stiffness_)(v, out); };
      else
        a = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { (*tangent_)(v, out); };
      m = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
        (use_state_ ? at_state_ : two_level_).apply(v, out);
      };
    } else {
      a = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = kt_.transpose() * v; };
      m = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
        out.resize(v.size());
        for (const auto& [first, inverse] : blocks_)
          out.segment(first, inverse.rows()) = inverse * v.segment(first, inverse.rows());
      };
    }
    KrylovSettings k;
    k.relative_tolerance = relative_tolerance;
    k.max_iterations = 20000;
    k.stop = stop;
    dq = Eigen::VectorXd::Zero(r.size());
    KrylovResult result =
        kinematics_ == Kinematics::small ? conjugate_gradients(a, m, r, dq, k) : gmres(a, m, r, dq, k);
    krylov_iterations += result.iterations;
    // An inexact Newton step converges for any forcing term below one: a GMRES solve that stalls
    // short of its tolerance but below 1e-2 is still taken (as in 2D).
    const auto taken = [&] {
      return (result.converged || (kinematics_ == Kinematics::finite && result.relative_residual <= 1e-2)) &&
             dq.allFinite();
    };
    if (method_ != StepMethod::matrix_free || kinematics_ != Kinematics::finite) return taken();
    // Stale once a solve needs twice the iterations of the first one it served (and more than a
    // handful), as in 2D: the next iterate rebuilds it.
    if (baseline_ < 0) baseline_ = result.iterations;
    if (result.iterations > std::max(30, 2 * baseline_)) stale_ = true;
    if (taken() || result.stopped) return taken();
    // The preconditioner of the reference (or of an earlier iterate) no longer serves a body that
    // has turned far from it: once an iterate, rebuild it about the body's state, the 2D engine's
    // remedy (engine/solve/newton_step.cpp), and solve again.
    if (rebuilt_at_ != iterate_ && rebuild_about_state()) {
      dq.setZero();
      result = gmres(a, m, r, dq, k);
      krylov_iterations += result.iterations;
      if (taken() || result.stopped) return taken();
    }
    return false;
  }

  // The preconditioner about the body's present state, from the tangent's products there.
  bool rebuild_about_state() {
    rebuilt_at_ = iterate_;
    stale_ = false;
    baseline_ = -1;
    const auto t0 = std::chrono::steady_clock::now();
    const bool built = at_state_.build(
        body_, dofs_, block(),
        [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { (*tangent_)(v, out); }, 30000, {}, true);
    rebuild_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    use_state_ = use_state_ || built;
    return built;
  }

  long long krylov_iterations = 0;
  double rebuild_seconds = 0;  // building preconditioners about iterates

 private:
  // Aggregates of 4^3 cells, 5^3 where that would give a coarse matrix of more than 30 000
  // unknowns, which is factorised up to 30 000 and inverted by a V-cycle above
  // (engine/solve/two_level_3d.h). Measured at 4.1 million particles (160^3, README "Three
  // dimensions"): 4^3 and the V-cycle 139 s, 5^3 118 s, 6^3 126 s; aggregates grown until the
  // factorisation fits (10^3) 148 s, their coarse space too poor (115 iterations against 76).
  int block() const { return 6.0 * double(body_.size()) / 64.0 > 30000 ? 5 : 4; }

  const Body3<Real>& body_;
  const DofMap3& dofs_;
  Kinematics kinematics_;
  StepMethod method_;
  std::optional<LinearStiffness3<Real>> stiffness_;
  std::optional<TangentProducts3<Real>> tangent_;
  TwoLevelPreconditioner3 two_level_;
  bool prepared_ = false;
  TwoLevelPreconditioner3 at_state_;  // about an iterate, once the reference's fails
  bool use_state_ = false;
  long long iterate_ = 0, rebuilt_at_ = -1;
  bool stale_ = false;
  int baseline_ = -1;  // GMRES iterations of the first solve the present preconditioner served
  SparseTransposed kt_;
  SparseSolver factor_;
  std::vector<int> same_particle_;
  std::vector<std::pair<int, Eigen::MatrixXd>> blocks_;
};

template <class Real>
bool newton_at(Body3<Real>& body, const StaticSettings& s, const SolveBudget& budget, const DofMap3& dofs,
               StepSolver<Real>& step, double load_scale, double target, int max_iterations,
               StaticResult& result, double& setup) {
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
      if (!step.prepare()) {
        result.failure =
            step.method() == StepMethod::direct
                ? "the tangent's factorisation failed (a part that can move without resistance, or a "
                  "body too large to factorise: linear_solver = \"auto\" solves those iteratively)"
                : "the preconditioner's coarse matrix is singular (a part that can move without "
                  "resistance)";
        return false;
      }
      setup += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      factored = true;
    }
    // The Krylov tolerance: the linear model's one step must reach the target; an inexact Newton
    // step (finite kinematics) need only reduce the residual by a forcing term of 1e-3 (as in 2D,
    // engine/solve/newton_step.cpp), tighter only as the target nears.
    const double to_target = 0.1 * target / std::max(r, 1e-300);
    const double inner = linear ? std::min(1e-2, to_target) : std::min(1e-2, std::max(1e-3, to_target));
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
  StepSolver<Real> step(body, dofs, s);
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
  result.setup_seconds = setup + step.rebuild_seconds;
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
