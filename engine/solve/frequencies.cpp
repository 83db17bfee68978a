#include "engine/solve/frequencies.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/model/dof_map.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/residual.h"
#include "engine/model/tangent.h"
#include "engine/solve/dof_vectors.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {

// The power iteration on M^-1 K over the free unknowns of either lattice.
template <class Real, int Dimension>
FrequencyEstimate highest_frequency(const Body<Real, Dimension>& body, int iterations) {
  // The iterate q and the forces F = -K q live in work columns, not in the body.
  ForceOperator<Real, Dimension> work(body);
  const auto& p = body.particles;
  const std::size_t n = body.size();
  constexpr int dofs = ParticleFlags<Dimension>::dofs;
  const double m = body.mass(), inertia = body.spin_inertia(), l0 = body.spacing();
  // A fixed pseudo-random start (a linear congruential sequence), so the estimate is
  // reproducible; every mode has a component in it.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53) - 0.5;
  };
  const auto q = state_columns(work);
  const auto f = force_columns(work);
  const auto free = [&](std::size_t i, int d) { return p.is_fixed(i, d) ? 0.0 : 1.0; };
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < dofs; ++d)
      (*q[std::size_t(d)])[i] = Real(1e-3 * (d < Dimension ? l0 : 1.0) * next() * free(i, d));
  FrequencyEstimate est;
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    work.evaluate(Kinematics::small);  // F = -K q, exactly linear
    const double qkq = -deterministic_sum(n, [&](std::size_t i) {
      double s = 0;
      for (int d = 0; d < dofs; ++d)
        s += free(i, d) * double((*q[std::size_t(d)])[i]) * (*f[std::size_t(d)])[i];
      return s;
    });
    const double qmq = deterministic_sum(n, [&](std::size_t i) {
      double translation = 0, rotation = 0;
      for (int d = 0; d < dofs; ++d) {
        const double v = (*q[std::size_t(d)])[i];
        if (d < Dimension)
          translation += v * v;
        else
          rotation += inertia * v * v;
      }
      return m * translation + rotation;
    });
    if (!(qmq > 0)) break;  // every dof fixed
    lambda = qkq / qmq;
    est.iterations = it + 1;
    // q <- M^-1 K q, scaled back to a small amplitude.
    const double norm = deterministic_sum(n, [&](std::size_t i) {
      double s = 0;
      for (int d = 0; d < dofs; ++d) {
        const double fd = (*f[std::size_t(d)])[i];
        const double a = d < Dimension ? fd / m : fd * l0 / inertia;
        s += free(i, d) * a * a;
      }
      return s;
    });
    if (!(norm > 0)) break;
    const double scale = 1e-3 * l0 * std::sqrt(double(dofs * n) / norm);
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < dofs; ++d)
        (*q[std::size_t(d)])[i] =
            Real(-scale * free(i, d) * (*f[std::size_t(d)])[i] / (d < Dimension ? m : inertia));
  }
  est.omega = std::sqrt(std::max(lambda, 0.0));
  return est;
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
