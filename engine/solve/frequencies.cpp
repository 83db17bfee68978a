#include "engine/solve/frequencies.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/model/dof_map.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/residual.h"
#include "engine/model/tangent.h"
#include "engine/model/tangent_3d.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {
namespace {

// The power iteration of each lattice: the same method over the unknowns of its particles.
template <class Real>
FrequencyEstimate highest_frequency_of(const Body<Real, 2>& body, int iterations) {
  // The iterate q and the forces F = -K q live in work columns, not in the body.
  ForceOperator<Real, 2> work(body);
  const auto& p = body.particles;
  const std::size_t n = body.size();
  const double m = body.mass(), inertia = body.spin_inertia(), l0 = body.spacing();
  // A fixed pseudo-random start (a linear congruential sequence), so the estimate is
  // reproducible; every mode has a component in it.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53) - 0.5;
  };
  const auto free_x = [&](std::size_t q) { return p.is_fixed(q, 0) ? 0.0 : 1.0; };
  const auto free_y = [&](std::size_t q) { return p.is_fixed(q, 1) ? 0.0 : 1.0; };
  const auto free_t = [&](std::size_t q) { return p.is_fixed(q, 2) ? 0.0 : 1.0; };
  for (std::size_t q = 0; q < n; ++q) {
    work.ux[q] = Real(1e-3 * l0 * next() * free_x(q));
    work.uy[q] = Real(1e-3 * l0 * next() * free_y(q));
    work.theta[q] = Real(1e-3 * next() * free_t(q));
  }
  FrequencyEstimate est;
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    work.evaluate(Kinematics::small);  // F = -K q, exactly linear
    const double qkq = -deterministic_sum(n, [&](std::size_t q) {
      return free_x(q) * work.ux[q] * work.fx[q] + free_y(q) * work.uy[q] * work.fy[q] +
             free_t(q) * work.theta[q] * work.torque[q];
    });
    const double qmq = deterministic_sum(n, [&](std::size_t q) {
      return m * (double(work.ux[q]) * work.ux[q] + double(work.uy[q]) * work.uy[q]) +
             inertia * double(work.theta[q]) * work.theta[q];
    });
    if (!(qmq > 0)) break;  // every dof fixed
    lambda = qkq / qmq;
    est.iterations = it + 1;
    // q <- M^-1 K q, scaled back to a small amplitude.
    const double norm = deterministic_sum(n, [&](std::size_t q) {
      const double ax = work.fx[q] / m, ay = work.fy[q] / m, at = work.torque[q] * l0 / inertia;
      return free_x(q) * ax * ax + free_y(q) * ay * ay + free_t(q) * at * at;
    });
    if (!(norm > 0)) break;
    const double scale = 1e-3 * l0 * std::sqrt(double(3 * n) / norm);
    for (std::size_t q = 0; q < n; ++q) {
      work.ux[q] = Real(-scale * free_x(q) * work.fx[q] / m);
      work.uy[q] = Real(-scale * free_y(q) * work.fy[q] / m);
      work.theta[q] = Real(-scale * free_t(q) * work.torque[q] / inertia);
    }
  }
  est.omega = std::sqrt(std::max(lambda, 0.0));
  return est;
}

template <class Real>
FrequencyEstimate highest_frequency_of(const Body<Real, 3>& body, int iterations) {
  // The iterate q and the forces F = -K q live in work columns, not in the body.
  ForceOperator<Real, 3> work(body);
  const auto& p = body.particles;
  const std::size_t n = body.size();
  const double m = body.mass(), inertia = body.spin_inertia(), l0 = body.spacing();
  // A fixed pseudo-random start, so that the estimate is reproducible.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53) - 0.5;
  };
  const auto q = state_columns(work);
  const auto f = force_columns(work);
  const auto free = [&](std::size_t i, int d) { return p.is_fixed(i, d) ? 0.0 : 1.0; };
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 6; ++d) (*q[d])[i] = Real(1e-3 * (d < 3 ? l0 : 1.0) * next() * free(i, d));
  FrequencyEstimate est;
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    work.evaluate(Kinematics::small);  // F = -K q
    const double qkq = -deterministic_sum(n, [&](std::size_t i) {
      double s = 0;
      for (int d = 0; d < 6; ++d) s += free(i, d) * double((*q[d])[i]) * (*f[d])[i];
      return s;
    });
    const double qmq = deterministic_sum(n, [&](std::size_t i) {
      double s = 0;
      for (int d = 0; d < 6; ++d) s += (d < 3 ? m : inertia) * double((*q[d])[i]) * (*q[d])[i];
      return s;
    });
    if (!(qmq > 0)) break;
    lambda = qkq / qmq;
    est.iterations = it + 1;
    const double norm = deterministic_sum(n, [&](std::size_t i) {
      double s = 0;
      for (int d = 0; d < 6; ++d) {
        const double a = d < 3 ? (*f[d])[i] / m : (*f[d])[i] * l0 / inertia;
        s += free(i, d) * a * a;
      }
      return s;
    });
    if (!(norm > 0)) break;
    const double scale = 1e-3 * l0 * std::sqrt(double(6 * n) / norm);
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 6; ++d) (*q[d])[i] = Real(-scale * free(i, d) * (*f[d])[i] / (d < 3 ? m : inertia));
  }
  est.omega = std::sqrt(std::max(lambda, 0.0));
  return est;
}

}  // namespace

template <class Real, int Dimension>
FrequencyEstimate highest_frequency(const Body<Real, Dimension>& body, int iterations) {
  return highest_frequency_of(body, iterations);
}

template <class Real, int Dimension>
FrequencyEstimate lowest_frequency(const Body<Real, Dimension>& body, double relative_tolerance,
                                   int max_iterations) {
  FrequencyEstimate est;
  const auto dofs = DofMap<Dimension>::of(body.particles);
  if (dofs.count == 0) return est;
  SparseSolver solver;
  if (!solver.factor(assemble_tangent(body, Kinematics::small, dofs), true)) return est;
  // Mass per equation.
  Eigen::VectorXd mass(dofs.count);
  for (std::size_t p = 0; p < body.size(); ++p)
    for (int dof = 0; dof < dofs.dofs; ++dof)
      if (const int e = dofs.at(p, dof); e >= 0)
        mass[e] = dof < Dimension ? body.mass() : body.spin_inertia();
  Eigen::VectorXd q = Eigen::VectorXd::Ones(dofs.count), x;
  double lambda = 0;
  for (int it = 0; it < max_iterations; ++it) {
    if (!solver.solve(mass.cwiseProduct(q), x)) return est;
    // Rayleigh quotient q.K q / q.M q with K x = M q: x.M q / x.M x.
    const double next = x.dot(mass.cwiseProduct(q)) / x.dot(mass.cwiseProduct(x));
    q = x / std::sqrt(x.dot(mass.cwiseProduct(x)));
    est.iterations = it + 1;
    const bool settled = std::abs(next - lambda) <= relative_tolerance * next;
    lambda = next;
    if (settled) break;
  }
  est.omega = std::sqrt(lambda);
  return est;
}

double stability_limit(const FrequencyEstimate& highest) {
  return highest.omega > 0 ? 2 / (1.02 * highest.omega) : 0;
}

template <class Real, int Dimension>
double stable_time_step(const Body<Real, Dimension>& body) {
  return stability_limit(highest_frequency(body));
}

#define MPSTOPO_FREQUENCIES(Real, D)                                              \
  template FrequencyEstimate highest_frequency(const Body<Real, D>&, int);        \
  template FrequencyEstimate lowest_frequency(const Body<Real, D>&, double, int); \
  template double stable_time_step(const Body<Real, D>&);
MPSTOPO_FREQUENCIES(float, 2)
MPSTOPO_FREQUENCIES(double, 2)
MPSTOPO_FREQUENCIES(float, 3)
MPSTOPO_FREQUENCIES(double, 3)
#undef MPSTOPO_FREQUENCIES

}  // namespace mpstopo
