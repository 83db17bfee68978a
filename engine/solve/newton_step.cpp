#include "engine/solve/newton_step.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/model/tangent.h"
#include "engine/solve/krylov.h"
#include "engine/solve/multilevel_preconditioner.h"
#include "engine/solve/solver_policy.h"

namespace mpstopo {
namespace {

constexpr SolverPolicy square = solver_policy<2>, cubic = solver_policy<3>;

// The Krylov tolerance of an inexact Newton step: the residual of the linear solve need only be
// small next to the nonlinear residual it is reducing (engine/solve/solver_policy.h).
// `residual()` gives the Newton residual; a policy whose forcing term is fixed never asks it.
template <class Residual>
double forcing_term(const SolverPolicy& policy, double target, Residual&& residual) {
  if (policy.forcing_min == policy.forcing_max) return policy.forcing_min;
  return std::min(policy.forcing_max,
                  std::max(policy.forcing_min, 0.1 * target / std::max(residual(), 1e-300)));
}

// The coarse levels of a lattice's multilevel preconditioner.
HierarchySettings hierarchy_of(const SolverPolicy& policy) {
  HierarchySettings settings;
  settings.first_level_direct_dofs = std::size_t(std::max(0, policy.coarse_direct_limit));
  return settings;
}

// The equations of the free rotations, which the Newton norm weighs by 1 / l0.
template <int Dimension>
std::vector<int> rotation_equations(const DofMap<Dimension>& dofs) {
  std::vector<int> rotations;
  for (std::size_t q = 0; q < dofs.equation.size() / std::size_t(dofs.dofs); ++q)
    for (int d = Dimension; d < dofs.dofs; ++d)
      if (const int e = dofs.at(q, d); e >= 0) rotations.push_back(e);
  return rotations;
}

// The Newton norm (engine/model/residual.h) of a vector of the free unknowns, for the conjugate
// gradients' test: |v|^2 + (1 / l0^2 - 1) sum of the rotations' entries squared, from one index a
// rotation, not a vector of weights (24 bytes a particle at the largest sizes).
std::function<double(const Eigen::VectorXd&)> newton_norm_of(const std::vector<int>& rotations,
                                                             double spacing) {
  return [&rotations, extra = 1 / (spacing * spacing) - 1](const Eigen::VectorXd& v) {
    double torques = 0;
    for (const int e : rotations) torques += v[e] * v[e];
    return std::sqrt(std::max(0.0, v.squaredNorm() + extra * torques));
  };
}

// Whether a preconditioner that served its first solve in `baseline` Krylov iterations is stale
// after one that took `iterations`.
bool stale_after(const SolverPolicy& policy, int baseline, int iterations) {
  return iterations > std::max(policy.stale_minimum, policy.stale_factor * baseline);
}

}  // namespace

template <class Real>
NewtonStep<Real, 2>::NewtonStep(const Body<Real, 2>& body, Kinematics kinematics, LinearSolver choice,
                                KernelPath kernel, const DofMap<2>& dofs)
    : body_(body), work_(body), kinematics_(kinematics), kernel_(kernel), dofs_(dofs) {
  if (choice == LinearSolver::direct)
    mode_ = Mode::direct;
  else if (choice == LinearSolver::matrix_free)
    mode_ = Mode::krylov_jacobi;
  else if (dofs.count <=
           (kinematics == Kinematics::finite ? square.direct_below_finite : square.direct_below_small))
    mode_ = Mode::direct;
  else
    // Finite differences of the kernel need double precision.
    mode_ = kinematics == Kinematics::small || std::is_same_v<Real, double> ? Mode::krylov_multilevel
                                                                            : Mode::direct;
}

template <class Real>
const kernels::StateView<Real>* NewtonStep<Real, 2>::iterate() const {
  return kinematics_ == Kinematics::finite ? &base_view_ : nullptr;
}

template <class Real>
bool NewtonStep<Real, 2>::factor_direct(std::string& failure) {
  if (!direct_.factor(assemble_tangent(body_, kinematics_, dofs_, iterate()),
                      kinematics_ == Kinematics::small)) {
    failure = "the tangent stiffness is singular: a mechanism, a part that can move without resistance";
    return false;
  }
  direct_ready_ = true;
  return true;
}

namespace {

// Adds the wall time of its scope to `total`.
class ScopeTimer {
 public:
  explicit ScopeTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~ScopeTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  ScopeTimer(const ScopeTimer&) = delete;
  ScopeTimer& operator=(const ScopeTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

template <class Real>
bool NewtonStep<Real, 2>::prepare(std::string& failure) {
  const ScopeTimer timer(setup_seconds_);
  // The finite-difference products need the iterate; the small model is linear and does not.
  if (kinematics_ == Kinematics::finite) {
    base_.save(body_.particles);
    base_view_ = base_.view();
  }
  direct_ready_ = false;
  if (mode_ == Mode::direct) {
    // The small model is linear: one factorisation serves every iterate.
    if (kinematics_ == Kinematics::small && direct_ready_once_) return direct_ready_ = true;
    direct_ready_once_ = kinematics_ == Kinematics::small;
    return factor_direct(failure);
  }
  multilevel_of_iterate_ = false;
  if (mode_ == Mode::krylov_multilevel && (!multilevel_ready_ || multilevel_stale_)) {
    // First from the linear stiffness; rebuilt from the tangent at the iterate when the Krylov
    // iterations show that the iterate has moved too far from what it was built of.
    const bool ok = (multilevel_ready_ && build_multilevel_at_iterate()) || build_multilevel_linear();
    if (!ok) {
      // The linear stiffness of a prestressed design may be singular where its tangent is not.
      mode_ = Mode::direct;
      return factor_direct(failure);
    }
    multilevel_ready_ = true;
  }
  // The small model's blocks are constant: found once.
  if (mode_ == Mode::krylov_jacobi && (kinematics_ == Kinematics::finite || jacobi_.empty()))
    jacobi_ = inverted_diagonal_blocks(body_, kinematics_, dofs_, iterate());
  return true;
}

template <class Real>
bool NewtonStep<Real, 2>::build_multilevel_linear() {
  multilevel_stale_ = false;
  multilevel_baseline_ = -1;
  const LinearOperator k = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_linear(v, out); };
  return multilevel_.build(body_, dofs_, square.aggregate_block,
                           inverted_diagonal_blocks(body_, Kinematics::small, dofs_), k, true, nullptr,
                           hierarchy_of(square));
}

template <class Real>
bool NewtonStep<Real, 2>::build_multilevel_at_iterate() {
  multilevel_stale_ = false;
  multilevel_baseline_ = -1;
  if (kinematics_ != Kinematics::finite) return false;
  std::vector<float> blocks = inverted_diagonal_blocks(body_, kinematics_, dofs_, iterate());
  const LinearOperator k = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_tangent(v, out); };
  multilevel_of_iterate_ = multilevel_.build(body_, dofs_, square.aggregate_block, std::move(blocks), k,
                                             false, iterate(), hierarchy_of(square));
  return multilevel_of_iterate_;
}

template <class Real>
void NewtonStep<Real, 2>::apply_linear(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  // The small model is linear: K v = -F_int(v), exactly.
  for_each_chunk(body_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const int ex = dofs_.at(q, 0), ey = dofs_.at(q, 1), et = dofs_.at(q, 2);
      work_.ux[q] = Real(ex >= 0 ? v[ex] : 0.0);
      work_.uy[q] = Real(ey >= 0 ? v[ey] : 0.0);
      work_.theta[q] = Real(et >= 0 ? v[et] : 0.0);
    }
  });
  work_.evaluate(Kinematics::small, kernel_);
  internal_force_into(work_, dofs_, -1.0, out);
}

template <class Real>
void NewtonStep<Real, 2>::apply_tangent(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  if (kinematics_ == Kinematics::small) {
    apply_linear(v, out);
    return;
  }
  // Central differences about the prepared iterate, with a step of 1e-6 l0 on the largest
  // component: truncation error ~1e-12 and rounding ~1e-10 of the product. (Forward differences,
  // one evaluation instead of two, err by ~1e-6 of a product; measured, that breaks GMRES under
  // block Jacobi, whose long recurrences amplify it to ~1e-3 of the residual, and saves little
  // under the multilevel preconditioner, where orthogonalisation and setup dominate.)
  const double largest = scaled_norm(body_, dofs_, v, true);
  if (!(largest > 0)) {
    out = Eigen::VectorXd::Zero(v.size());
    return;
  }
  const double h = 1e-6 * body_.spacing() / largest;
  set_state(work_, dofs_, base_, v, h);
  work_.evaluate(kinematics_, kernel_);
  Eigen::VectorXd plus;
  internal_force_into(work_, dofs_, 1.0, plus);
  set_state(work_, dofs_, base_, v, -h);
  work_.evaluate(kinematics_, kernel_);
  internal_force_into(work_, dofs_, 1.0, out);
  out = (out - plus) / (2 * h);
}

template <class Real>
void NewtonStep<Real, 2>::apply_preconditioner(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  if (mode_ == Mode::krylov_multilevel)
    multilevel_.apply(v, out);
  else
    apply_block_jacobi(jacobi_, dofs_, v, out);
}

template <class Real>
bool NewtonStep<Real, 2>::solve(Eigen::VectorXd rhs, Eigen::VectorXd& x, double target) {
  if (mode_ == Mode::direct || direct_ready_) return direct_.solve(rhs, x);
  const double rhs_norm = rhs.norm();
  const bool linear_cg = kinematics_ == Kinematics::small;
  KrylovSettings ks;
  // The linear model is solved to the Newton target at once, in the Newton norm (torques weighed
  // by 1 / l0, engine/model/residual.h), to a tenth of it for the drift of the recursive residual.
  // The nonlinear model is solved inexactly, Newton refines.
  if (linear_cg) {
    if (torque_dofs_.empty()) torque_dofs_ = rotation_equations(dofs_);
    ks.norm = newton_norm_of(torque_dofs_, body_.spacing());
    ks.relative_tolerance = std::max(1e-15, 0.1 * target / std::max(ks.norm(rhs), 1e-300));
  } else {
    ks.relative_tolerance = forcing_term(square, target, [&] { return newton_norm(body_, dofs_, rhs); });
  }
  ks.max_iterations =
      mode_ == Mode::krylov_multilevel && !linear_cg ? square.gmres_limit : square.krylov_limit;
  ks.restart = square.gmres_restart;
  ks.stop = stop_;
  // Block Jacobi has no fallback (the body is too large to factorise): its slow but steady
  // cycles go on, and only a cycle that lowers nothing ends the solve.
  if (mode_ == Mode::krylov_jacobi) ks.stagnation = 0;
  const LinearOperator a = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_tangent(v, out); };
  const LinearOperator m = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    apply_preconditioner(v, out);
  };
  x = Eigen::VectorXd::Zero(rhs.size());
  if (linear_cg) {
    const KrylovResult r = conjugate_gradients(a, m, std::move(rhs), x, ks);
    krylov_iterations_ += r.iterations;
    return r.converged && x.allFinite();
  }
  KrylovResult r = gmres(a, m, rhs, x, ks);
  krylov_iterations_ += r.iterations;
  const auto rebuilt = [&] {
    const ScopeTimer timer(setup_seconds_);
    return build_multilevel_at_iterate();
  };
  if (!(r.converged && x.allFinite()) && mode_ == Mode::krylov_multilevel && !multilevel_of_iterate_ &&
      rebuilt()) {
    // A preconditioner of an earlier state, or of the linear stiffness, that no longer serves:
    // once more with the tangent of this iterate, before a factorisation.
    x.setZero();
    r = gmres(a, m, rhs, x, ks);
    krylov_iterations_ += r.iterations;
  }
  if (!r.converged && !r.residual_is_true && x.allFinite()) {
    Eigen::VectorXd ax;
    apply_tangent(x, ax);
    r.relative_residual = (rhs - ax).norm() / rhs_norm;
  }
  if (mode_ == Mode::krylov_multilevel && kinematics_ == Kinematics::finite) {
    // Stale once a solve needs twice the iterations of the first one it served (and more than a
    // handful): the next iterate rebuilds it.
    if (multilevel_baseline_ < 0) multilevel_baseline_ = r.iterations;
    if (!r.converged || stale_after(square, multilevel_baseline_, r.iterations)) multilevel_stale_ = true;
  }
  if (x.allFinite() && (r.converged || r.relative_residual <= square.acceptable_forcing)) return true;
  if (mode_ == Mode::krylov_jacobi || r.stopped) return false;  // too large to factorise, or told to stop
  // The step falls back to the assembled tangent of the prepared iterate. After two such steps
  // the preconditioner does not serve this body (measured: a body at Poisson's ratio 0.49999,
  // where it stalls at 0.99 of the residual) and the rest of the solve is direct.
  if (++fallbacks_ >= 2) mode_ = Mode::direct;
  std::string failure;
  bool factored = false;
  {
    const ScopeTimer timer(setup_seconds_);
    factored = factor_direct(failure);
  }
  return factored && direct_.solve(rhs, x);
}

template class NewtonStep<float, 2>;
template class NewtonStep<double, 2>;

// The cubic lattice's step.

template <class Real>
NewtonStep<Real, 3>::NewtonStep(const Body<Real, 3>& body, Kinematics kinematics, LinearSolver choice,
                                KernelPath kernel, const DofMap<3>& dofs)
    : body_(body), dofs_(dofs), kinematics_(kinematics), kernel_(kernel) {
  // The matrix-free products need double precision: in float they would floor the Krylov
  // residual near float's resolution (and the finite differences lose their digits); the
  // assembled tangent then.
  const Method iterative = std::is_same_v<Real, double> ? Method::matrix_free : Method::assembled_krylov;
  const int direct_limit =
      kinematics == Kinematics::small ? cubic.direct_below_small : cubic.direct_below_finite;
  if (choice == LinearSolver::direct || (choice == LinearSolver::automatic && dofs.count <= direct_limit))
    method_ = Method::direct;
  else
    method_ = iterative;
  // The work columns of the matrix-free products, only for the solves that use them.
  if (method_ == Method::matrix_free) work_.emplace(body);
  same_particle_.assign(std::size_t(dofs.count), 0);
  for (std::size_t e = 0; e < dofs.equation.size(); ++e)
    if (dofs.equation[e] >= 0) same_particle_[std::size_t(dofs.equation[e])] = int(e / 6);
}

// The larger aggregates where the smaller would give a coarse matrix of more than
// coarse_direct_limit unknowns (engine/solve/solver_policy.h).
template <class Real>
int NewtonStep<Real, 3>::block() const {
  const int b = cubic.aggregate_block;
  return 6.0 * double(body_.size()) / double(b * b * b) > cubic.coarse_direct_limit
             ? cubic.large_aggregate_block
             : b;
}

template <class Real>
void NewtonStep<Real, 3>::apply_linear(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  ForceOperator<Real, 3>& w = *work_;
  const auto to = state_columns(w);
  for_each_chunk(body_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      for (int d = 0; d < 6; ++d) {
        const int e = dofs_.at(q, d);
        (*to[std::size_t(d)])[q] = Real(e >= 0 ? v[e] : 0.0);
      }
  });
  w.evaluate(Kinematics::small, kernel_);
  out.setZero(dofs_.count);
  add_internal_force(w, dofs_, -1.0, out);
}

// K v at the prepared iterate under finite kinematics, by central differences of the kernel's
// forces, -(F(q + h v) - F(q - h v)) / 2h: the tangent without assembling it. h moves the largest
// unknown of v by 1e-6 l0 (a rotation by 1e-6 rad): the truncation error (h^2) and the
// cancellation (1e-16 |F| / h) are both far below the Krylov tolerance. The products are the
// tangent's about the prepared iterate, as a factorisation of it would be, whatever the body's
// state when they are taken: the natural monotonicity test's simplified steps are then
// J(x_k)^-1 F(x_trial), as with the direct solve. (Taken about the trial state instead, the test
// rejected steps the direct solve's accepted: a cantilever at PL^2/EI = 3 took 125 Newton
// iterations over 15 load steps where it now takes 17 in one.)
template <class Real>
void NewtonStep<Real, 3>::apply_tangent(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  if (kinematics_ == Kinematics::small) return apply_linear(v, out);
  out.setZero(dofs_.count);
  const double largest = scaled_norm(body_, dofs_, v, true);
  if (!(largest > 0)) return;
  const double h = 1e-6 * body_.spacing() / largest;
  ForceOperator<Real, 3>& w = *work_;
  set_state(w, dofs_, base_, v, h);
  w.evaluate(Kinematics::finite, kernel_);
  add_internal_force(w, dofs_, -0.5 / h, out);
  set_state(w, dofs_, base_, v, -h);
  w.evaluate(Kinematics::finite, kernel_);
  add_internal_force(w, dofs_, 0.5 / h, out);
}

template <class Real>
bool NewtonStep<Real, 3>::prepare(std::string& failure) {
  const ScopeTimer timer(setup_seconds_);
  inner_pending_ = true;
  if (method_ == Method::matrix_free) {
    // The linear stiffness's preconditioner, once; under finite kinematics the tangent's
    // products about this iterate, and the preconditioner rebuilt about it if solve() found the
    // last one stale (a failed solve rebuilds at once).
    ++iterate_;
    if (kinematics_ == Kinematics::finite) {
      base_.save(body_.particles);
      if (stale_) rebuild_about_state();
    }
    if (!prepared_)
      prepared_ = linear_.build(
          body_, dofs_, block(), inverted_diagonal_blocks(body_, Kinematics::small, dofs_),
          [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_linear(v, out); }, true, nullptr,
          hierarchy_of(cubic));
    if (!prepared_)
      failure = "the preconditioner's coarse matrix is singular (a part that can move without resistance)";
    return prepared_;
  }
  // The linear model's tangent is constant: one factorisation serves every correction.
  if (kinematics_ == Kinematics::small && factored_once_) return true;
  kt_ = assemble_tangent(body_, kinematics_, dofs_);
  if (method_ == Method::direct) {
    factored_once_ = factor_.factor(kt_, kinematics_ == Kinematics::small);
    if (!factored_once_)
      failure =
          "the tangent's factorisation failed (a part that can move without resistance, or a body too large "
          "to factorise: linear_solver = \"auto\" solves those iteratively)";
    return factored_once_;
  }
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
  factored_once_ = true;
  return true;
}

template <class Real>
bool NewtonStep<Real, 3>::solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x, double target) {
  const bool linear = kinematics_ == Kinematics::small;
  if (inner_pending_) {
    // The Krylov tolerance: the linear model's one step must reach the target (to a tenth, held
    // below forcing_max); an inexact Newton step (finite kinematics) need only reduce the residual
    // by a forcing term.
    inner_pending_ = false;
    const double r = newton_norm(body_, dofs_, rhs);
    inner_ = linear ? std::max(1e-15, 0.1 * target / std::max(r, 1e-300))
                    : forcing_term(cubic, target, [r] { return r; });
  }
  if (method_ == Method::direct) return factor_.solve(rhs, x);
  LinearOperator a, m;
  if (method_ == Method::matrix_free) {
    // Products of the tangent at the iterate (of the linear stiffness for small kinematics),
    // preconditioned by the linear stiffness's multilevel preconditioner, or the one rebuilt about
    // an iterate.
    a = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_tangent(v, out); };
    m = [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
      (use_state_ ? at_state_ : linear_).apply(v, out);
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
  k.relative_tolerance = inner_;
  if (linear) {
    // As on the square lattice: the linear model's one step is solved to the Newton target at
    // once, in the Newton norm, to a tenth of it for the drift of the recursive residual.
    if (rotations_.empty()) rotations_ = rotation_equations(dofs_);
    k.norm = newton_norm_of(rotations_, body_.spacing());
  }
  k.max_iterations = linear ? cubic.krylov_limit : cubic.gmres_limit;
  k.restart = cubic.gmres_restart;
  k.stop = stop_;
  x = Eigen::VectorXd::Zero(rhs.size());
  KrylovResult result = linear ? conjugate_gradients(a, m, rhs, x, k) : gmres(a, m, rhs, x, k);
  krylov_iterations_ += result.iterations;
  // An inexact Newton step converges for any forcing term below one: a GMRES solve that stalls
  // short of its tolerance but below 1e-2 is still taken (as on the square lattice).
  const auto taken = [&] {
    return (result.converged || (!linear && result.relative_residual <= cubic.acceptable_forcing)) &&
           x.allFinite();
  };
  if (method_ != Method::matrix_free || linear) return taken();
  // Stale once a solve needs twice the iterations of the first one it served (and more than a
  // handful): the next iterate rebuilds it.
  if (baseline_ < 0) baseline_ = result.iterations;
  if (stale_after(cubic, baseline_, result.iterations)) stale_ = true;
  if (taken() || result.stopped) return taken();
  // The preconditioner of the reference (or of an earlier iterate) no longer serves a body that
  // has turned far from it: once an iterate, rebuild it about the body's state and solve again.
  const auto rebuilt = [&] {
    const ScopeTimer timer(setup_seconds_);
    return rebuild_about_state();
  };
  if (rebuilt_at_ != iterate_ && rebuilt()) {
    x.setZero();
    result = gmres(a, m, rhs, x, k);
    krylov_iterations_ += result.iterations;
    if (taken() || result.stopped) return taken();
  }
  return false;
}

template <class Real>
bool NewtonStep<Real, 3>::rebuild_about_state() {
  rebuilt_at_ = iterate_;
  stale_ = false;
  baseline_ = -1;
  // About the body's present state: its diagonal blocks and the arms of the rotation modes.
  const StateViewOf<Real, 3> state = body_.state_view();
  const bool built = at_state_.build(
      body_, dofs_, block(), inverted_diagonal_blocks(body_, Kinematics::finite, dofs_),
      [this](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_tangent(v, out); }, false, &state,
      hierarchy_of(cubic));
  use_state_ = use_state_ || built;
  return built;
}

template class NewtonStep<float, 3>;
template class NewtonStep<double, 3>;

}  // namespace mpstopo
