#include "engine/solve/frequencies_3d.h"

#include <cmath>
#include <cstdint>

#include "engine/model/force_evaluator_3d.h"
#include "engine/model/residual.h"
#include "engine/model/tangent_3d.h"
#include "engine/solve/sparse_solver.h"

namespace mpstopo {

template <class Real>
FrequencyEstimate highest_frequency(Body3<Real>& body, int iterations) {
  auto& p = body.particles;
  const Particles3<Real> saved = p;
  const std::size_t n = body.size();
  const double m = body.mass(), inertia = body.spin_inertia(), l0 = body.spacing();
  // A fixed pseudo-random start, so that the estimate is reproducible.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53) - 0.5;
  };
  Column<Real>* q[6] = {&p.ux, &p.uy, &p.uz, &p.tx, &p.ty, &p.tz};
  Column<Real>* f[6] = {&p.fx, &p.fy, &p.fz, &p.mx, &p.my, &p.mz};
  const auto free = [&](std::size_t i, int d) { return p.is_fixed(i, d) ? 0.0 : 1.0; };
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 6; ++d) (*q[d])[i] = Real(1e-3 * (d < 3 ? l0 : 1.0) * next() * free(i, d));
  FrequencyEstimate est;
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    evaluate_forces(body, Kinematics::small);  // F = -K q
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
  p = saved;
  est.omega = std::sqrt(std::max(lambda, 0.0));
  return est;
}

template <class Real>
FrequencyEstimate lowest_frequency(const Body3<Real>& body, double relative_tolerance, int max_iterations) {
  FrequencyEstimate est;
  const DofMap3 dofs = DofMap3::of(body.particles);
  if (dofs.count == 0) return est;
  SparseSolver solver;
  if (!solver.factor(assemble_tangent(body, Kinematics::small, dofs), true)) return est;
  Eigen::VectorXd mass(dofs.count);
  for (std::size_t p = 0; p < body.size(); ++p)
    for (int d = 0; d < 6; ++d)
      if (const int e = dofs.at(p, d); e >= 0) mass[e] = d < 3 ? body.mass() : body.spin_inertia();
  Eigen::VectorXd q = Eigen::VectorXd::Ones(dofs.count), x;
  double lambda = 0;
  for (int it = 0; it < max_iterations; ++it) {
    if (!solver.solve(mass.cwiseProduct(q), x)) return est;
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

template <class Real>
double stable_time_step(Body3<Real>& body) {
  return stability_limit(highest_frequency(body));
}

template FrequencyEstimate highest_frequency(Body3<float>&, int);
template FrequencyEstimate highest_frequency(Body3<double>&, int);
template FrequencyEstimate lowest_frequency(const Body3<float>&, double, int);
template FrequencyEstimate lowest_frequency(const Body3<double>&, double, int);
template double stable_time_step(Body3<float>&);
template double stable_time_step(Body3<double>&);

}  // namespace mpstopo
