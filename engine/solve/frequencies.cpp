#include "engine/solve/frequencies.h"

#include <cmath>
#include <vector>

#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/residual.h"
#include "engine/model/tangent.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {

template <class Real>
FrequencyEstimate highest_frequency(const Body<Real>& body, int iterations) {
  // The iterate q and the forces F = -K q live in work columns, not in the body.
  ForceOperator<Real> work(body);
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
FrequencyEstimate lowest_frequency(const Body<Real>& body, double relative_tolerance, int max_iterations) {
  FrequencyEstimate est;
  const DofMap dofs = DofMap::of(body.particles);
  if (dofs.count == 0) return est;
  SparseSolver solver;
  if (!solver.factor(assemble_tangent(body, Kinematics::small, dofs), true)) return est;
  // Mass per equation.
  Eigen::VectorXd mass(dofs.count);
  for (std::size_t p = 0; p < body.size(); ++p)
    for (int dof = 0; dof < 3; ++dof)
      if (const int e = dofs.at(p, dof); e >= 0) mass[e] = dof < 2 ? body.mass() : body.spin_inertia();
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

template <class Real>
double stable_time_step(const Body<Real>& body) {
  return stability_limit(highest_frequency(body));
}

template FrequencyEstimate highest_frequency(const Body<float>&, int);
template FrequencyEstimate highest_frequency(const Body<double>&, int);
template FrequencyEstimate lowest_frequency(const Body<float>&, double, int);
template FrequencyEstimate lowest_frequency(const Body<double>&, double, int);
template double stable_time_step(const Body<float>&);
template double stable_time_step(const Body<double>&);

}  // namespace mpstopo
