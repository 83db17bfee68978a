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

// The Krylov tolerance of an inexact Newton step: the residual of the linear solve need only be
// small next to the nonlinear residual it is reducing (engine/solve/solver_policy.h).
// `residual()` gives the Newton residual; a policy whose forcing term is fixed never asks it.
template <class Residual>
double forcing_term(const SolverPolicy& policy, double target, Residual&& residual) {
  if (policy.forcing_min == policy.forcing_max) return policy.forcing_min;
  return std::min(policy.forcing_max,
                  std::max(policy.forcing_min, 0.1 * target / std::max(residual(), 1e-300)));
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

template <class Real, int Dimension>
NewtonStep<Real, Dimension>::NewtonStep(const Body<Real, Dimension>& body, Kinematics kinematics,
                                        LinearSolver choice, KernelPath kernel, const DofMap<Dimension>& dofs,
                                        const SolverPolicy& policy)
    : body_(body), policy_(policy), kinematics_(kinematics), kernel_(kernel), dofs_(dofs) {
  // Whether the kernel's products serve the Krylov solves: always in double; in single precision
  // the small model's where the policy says so (finite differences need double precision).
  const bool products = std::is_same_v<Real, double> ||
                        (kinematics == Kinematics::small && !policy_.single_precision_assembled);
  const Mode krylov = products ? Mode::multilevel : Mode::assembled;
  const int direct_limit =
      kinematics == Kinematics::finite ? policy_.direct_below_finite : policy_.direct_below_small;
  switch (choice) {
    case LinearSolver::direct:
      mode_ = Mode::direct;
      break;
    case LinearSolver::block_jacobi:
      mode_ = Mode::block_jacobi;
      break;
    case LinearSolver::matrix_free:
      mode_ = krylov;
      break;
    case LinearSolver::automatic:
      mode_ = dofs.count <= direct_limit || !(products || policy_.single_precision_assembled) ? Mode::direct
                                                                                              : krylov;
      break;
  }
  may_fall_back_ = choice == LinearSolver::automatic && mode_ == Mode::multilevel &&
                   (policy_.fallback_direct_limit < 0 || dofs.count <= policy_.fallback_direct_limit);
  // The work columns of the kernel's products, only for the solves that use them.
  if (mode_ == Mode::multilevel || mode_ == Mode::block_jacobi) work_.emplace(body);
}

template <class Real, int Dimension>
const StateViewOf<Real, Dimension>* NewtonStep<Real, Dimension>::iterate() const {
  return kinematics_ == Kinematics::finite ? &base_view_ : nullptr;
}

template <class Real, int Dimension>
MultilevelShape NewtonStep<Real, Dimension>::multilevel_shape() const {
  return mpstopo::multilevel_shape<Dimension>(policy_, body_.size(), body_.stencil().reach());
}

template <class Real, int Dimension>
bool NewtonStep<Real, Dimension>::factor_direct(std::string& failure) {
  SparseTransposed k = assemble_tangent(body_, kinematics_, dofs_, iterate());
  if (shift_ > 0)
    for (int e = 0; e < k.outerSize(); ++e) k.coeffRef(e, e) += shift_ * std::abs(k.coeff(e, e));
  if (!direct_.factor(k, kinematics_ == Kinematics::small)) {
    failure =
        "the tangent stiffness cannot be factorised: a mechanism (a part that can move without "
        "resistance), or a body too large to factorise (linear_solver = \"auto\" solves those "
        "iteratively)";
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

template <class Real, int Dimension>
bool NewtonStep<Real, Dimension>::prepare(std::string& failure) {
  const ScopeTimer timer(setup_seconds_);
  const bool small = kinematics_ == Kinematics::small;
  // The finite-difference products need the iterate; the small model is linear and does not.
  if (!small) {
    base_.save(body_.particles);
    base_view_ = base_.view();
  }
  direct_ready_ = false;
  forcing_pending_ = true;
  switch (mode_) {
    case Mode::direct:
      // The small model is linear: one factorisation serves every iterate.
      if (small && direct_ready_once_) return direct_ready_ = true;
      direct_ready_once_ = small;
      return factor_direct(failure);
    case Mode::multilevel:
      multilevel_of_iterate_ = false;
      if (!multilevel_ready_ || multilevel_stale_) {
        // First from the linear stiffness; rebuilt from the tangent at the iterate when the Krylov
        // iterations show that the iterate has moved too far from what it was built of.
        if (!(multilevel_ready_ && build_multilevel_at_iterate()) && !build_multilevel_linear()) {
          // The linear stiffness of a prestressed design may be singular where its tangent is not.
          if (may_fall_back_) {
            mode_ = Mode::direct;
            return factor_direct(failure);
          }
          failure =
              "the preconditioner's coarse matrix is singular (a part that can move without resistance)";
          return false;
        }
        multilevel_ready_ = true;
      }
      return true;
    case Mode::block_jacobi:
      // The small model's blocks are constant: found once.
      if (!small || jacobi_.empty()) jacobi_ = inverted_diagonal_blocks(body_, kinematics_, dofs_, iterate());
      return true;
    case Mode::assembled:
      if (small && !jacobi_.empty()) return true;
      assembled_ = assemble_tangent(body_, kinematics_, dofs_, iterate());
      jacobi_ = inverted_diagonal_blocks(body_, kinematics_, dofs_, iterate());
      return true;
  }
  return false;
}

template <class Real, int Dimension>
bool NewtonStep<Real, Dimension>::build_multilevel_linear() {
  multilevel_stale_ = false;
  multilevel_baseline_ = -1;
  const LinearOperator k = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_linear(v, out); };
  const MultilevelShape shape = multilevel_shape();
  return multilevel_.build(body_, dofs_, shape.block,
                           inverted_diagonal_blocks(body_, Kinematics::small, dofs_), k, true, nullptr,
                           shape.hierarchy);
}

template <class Real, int Dimension>
bool NewtonStep<Real, Dimension>::build_multilevel_at_iterate() {
  multilevel_stale_ = false;
  multilevel_baseline_ = -1;
  if (kinematics_ != Kinematics::finite) return false;
  std::vector<float> blocks = inverted_diagonal_blocks(body_, kinematics_, dofs_, iterate());
  const LinearOperator k = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_tangent(v, out); };
  const MultilevelShape shape = multilevel_shape();
  multilevel_of_iterate_ =
      multilevel_.build(body_, dofs_, shape.block, std::move(blocks), k, false, iterate(), shape.hierarchy);
  return multilevel_of_iterate_;
}

template <class Real, int Dimension>
void NewtonStep<Real, Dimension>::apply_linear(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  // The small model is linear: K v = -F_int(v), exactly.
  ForceOperator<Real, Dimension>& w = *work_;
  const auto to = state_columns(w);
  for_each_chunk(body_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      for (int d = 0; d < dofs_.dofs; ++d) {
        const int e = dofs_.at(q, d);
        (*to[std::size_t(d)])[q] = Real(e >= 0 ? v[e] : 0.0);
      }
  });
  w.evaluate(Kinematics::small, kernel_);
  internal_force_into(w, dofs_, -1.0, out);
}

template <class Real, int Dimension>
void NewtonStep<Real, Dimension>::apply_tangent(const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  if (mode_ == Mode::assembled) {
    out = assembled_.transpose() * v;
    return;
  }
  if (kinematics_ == Kinematics::small) {
    apply_linear(v, out);
    return;
  }
  // Central differences about the prepared iterate, -(F(q + h v) - F(q - h v)) / 2h, with h moving
  // the largest unknown of v by 1e-6 l0 (a rotation by 1e-6 rad): truncation error ~1e-12 and
  // rounding ~1e-10 of the product. (Forward differences, one evaluation instead of two, err by
  // ~1e-6 of a product; measured, that breaks GMRES under block Jacobi, whose long recurrences
  // amplify it to ~1e-3 of the residual, and saves little under the multilevel preconditioner,
  // where orthogonalisation and setup dominate.) The products are the tangent's about the prepared
  // iterate whatever the body's state when they are taken, as a factorisation of it would be: the
  // natural monotonicity test's simplified steps are then J(x_k)^-1 F(x_trial). (Taken about the
  // trial state instead, the test rejected steps the direct solve's accepted: a cubic cantilever
  // at PL^2/EI = 3 took 125 Newton iterations over 15 load steps where it takes 17 in one.)
  const double largest = scaled_norm(body_, dofs_, v, true);
  if (!(largest > 0)) {
    out = Eigen::VectorXd::Zero(v.size());
    return;
  }
  const double h = 1e-6 * body_.spacing() / largest;
  ForceOperator<Real, Dimension>& w = *work_;
  set_state(w, dofs_, base_, v, h);
  w.evaluate(kinematics_, kernel_);
  Eigen::VectorXd plus;
  internal_force_into(w, dofs_, 1.0, plus);
  set_state(w, dofs_, base_, v, -h);
  w.evaluate(kinematics_, kernel_);
  internal_force_into(w, dofs_, 1.0, out);
  out = (out - plus) / (2 * h);
}

template <class Real, int Dimension>
void NewtonStep<Real, Dimension>::apply_preconditioner(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  if (mode_ == Mode::multilevel)
    multilevel_.apply(v, out);
  else
    apply_block_jacobi(jacobi_, dofs_, v, out);
}

template <class Real, int Dimension>
bool NewtonStep<Real, Dimension>::solve(Eigen::VectorXd rhs, Eigen::VectorXd& x, double target) {
  if (mode_ == Mode::direct || direct_ready_) return direct_.solve(rhs, x);
  const double rhs_norm = rhs.norm();
  const bool linear = kinematics_ == Kinematics::small;
  KrylovSettings ks;
  // The linear model is solved to the Newton target at once, in the Newton norm (torques weighed
  // by 1 / l0, engine/model/residual.h), to a tenth of it for the drift of the recursive residual.
  // The nonlinear model is solved inexactly, Newton refines.
  if (linear) {
    if (rotation_equations_.empty()) rotation_equations_ = rotation_equations(dofs_);
    ks.norm = newton_norm_of(rotation_equations_, body_.spacing());
    ks.relative_tolerance = std::max(1e-15, 0.1 * target / std::max(ks.norm(rhs), 1e-300));
  } else {
    if (forcing_pending_)
      forcing_ = forcing_term(policy_, target, [&] { return newton_norm(body_, dofs_, rhs); });
    forcing_pending_ = false;
    ks.relative_tolerance = forcing_;
  }
  ks.max_iterations = mode_ == Mode::multilevel && !linear ? policy_.gmres_limit : policy_.krylov_limit;
  ks.restart = policy_.gmres_restart;
  ks.stop = stop_;
  // Block Jacobi has no fallback (the body is too large to factorise): its slow but steady
  // cycles go on, and only a cycle that lowers nothing ends the solve.
  if (mode_ == Mode::block_jacobi) ks.stagnation = 0;
  const LinearOperator a = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { apply_tangent(v, out); };
  const LinearOperator m = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    apply_preconditioner(v, out);
  };
  x = Eigen::VectorXd::Zero(rhs.size());
  if (linear) {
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
  if (!(r.converged && x.allFinite()) && !r.stopped && mode_ == Mode::multilevel && !multilevel_of_iterate_ &&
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
  if (mode_ == Mode::multilevel) {
    // Stale once a solve needs twice the iterations of the first one it served (and more than a
    // handful), or fails: the next iterate rebuilds it.
    if (multilevel_baseline_ < 0) multilevel_baseline_ = r.iterations;
    if (!r.converged || stale_after(policy_, multilevel_baseline_, r.iterations)) multilevel_stale_ = true;
  }
  // An inexact Newton step converges for any forcing term below one: a GMRES solve that stalls
  // short of its tolerance is still taken up to acceptable_forcing.
  if (x.allFinite() && (r.converged || r.relative_residual <= policy_.acceptable_forcing)) return true;
  if (!may_fall_back_ || r.stopped) return false;
  // The step falls back to the assembled tangent of the prepared iterate. After two such steps
  // the preconditioner does not serve this body (measured on the square lattice: a body at
  // Poisson's ratio 0.49999, where it stalls at 0.99 of the residual) and the rest of the solve
  // is direct.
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
template class NewtonStep<float, 3>;
template class NewtonStep<double, 3>;

}  // namespace mpstopo
