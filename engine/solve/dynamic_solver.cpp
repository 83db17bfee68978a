#include "engine/solve/dynamic_solver.h"

#include <chrono>
#include <cmath>

#include "engine/solve/frequencies.h"
#include "engine/solve/solver_keys.h"
#include "engine/solve/time_integration.h"

namespace mpstopo {

template <class Real>
DynamicResult solve_dynamic(Body<Real>& body, const DynamicSettings& s,
                            const std::vector<ProbeSelection>& probes) {
  validate(s);
  const auto start = std::chrono::steady_clock::now();
  DynamicResult result;
  auto& p = body.particles;
  const FrequencyEstimate high = highest_frequency(body);
  result.highest_frequency = high.omega;
  result.stability_limit = stability_limit(high);
  if (!(result.stability_limit > 0)) {
    result.failure = "no free degree of freedom to integrate";
    return result;
  }
  if (s.damping_ratio > 0) {
    result.lowest_frequency = lowest_frequency(body).omega;
    if (!(result.lowest_frequency > 0)) {
      result.failure =
          "damping needs the first natural frequency, and the supports do not stop "
          "every rigid motion";
      return result;
    }
    result.damping_coefficient = 2 * s.damping_ratio * result.lowest_frequency;
  }
  // A whole number of steps per output interval; an end time that is not a whole number of
  // intervals ends with a shorter last interval (its own whole number of steps, no longer than
  // dt), so that the run stops at end_time exactly and samples it.
  const double target = s.time_step_factor * result.stability_limit;
  const long long per_sample = std::max(1LL, (long long)std::ceil(s.output_interval / target));
  const double dt = s.output_interval / double(per_sample);
  const long long whole = (long long)std::floor(s.end_time / s.output_interval + 1e-9);
  const double rest = s.end_time - double(whole) * s.output_interval;
  const bool partial = rest > 1e-9 * s.output_interval;
  const long long samples = whole + (partial ? 1 : 0);
  result.time_step = dt;

  const auto sample = [&](double t) {
    result.history.time.push_back(t);
    auto& row = result.history.displacement.emplace_back();
    bool finite = true;
    for (const auto& probe : probes) {
      row.push_back(probe_displacement(body, probe));
      finite = finite && std::isfinite(row.back()[0]) && std::isfinite(row.back()[1]);
    }
    return finite;
  };
  const auto state_finite = [&] {
    bool ok = true;
    for (std::size_t q = 0; q < body.size() && ok; ++q)
      ok = std::isfinite(p.ux[q]) && std::isfinite(p.uy[q]) && std::isfinite(p.theta[q]);
    return ok;
  };
  sample(0);
  for (long long k = 1; k <= samples; ++k) {
    const bool last_partial = partial && k == samples;
    const long long steps = last_partial ? std::max(1LL, (long long)std::ceil(rest / dt)) : per_sample;
    const StepSettings step{last_partial ? rest / double(steps) : dt, result.damping_coefficient, 1.0,
                            s.kernel};
    for (long long n = 0; n < steps; ++n) {
      evaluate_forces(body, s.kinematics, s.kernel);
      integrate_step(body, step);
      ++result.steps;
    }
    const double t = last_partial ? s.end_time : double(k) * s.output_interval;
    if (!sample(t) || !state_finite()) {
      result.failure = "the state became non-finite at t = " + std::to_string(t) +
                       " s: the motion is unstable at this time step";
      break;
    }
    if (s.progress) s.progress(t, result.steps);
    if (s.interrupt && s.interrupt->load(std::memory_order_relaxed)) {
      result.failure = "interrupted at t = " + std::to_string(t) + " s";
      result.interrupted = true;
      break;
    }
  }
  evaluate_forces(body, s.kinematics, s.kernel);
  result.finished = result.failure.empty();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

template DynamicResult solve_dynamic(Body<float>&, const DynamicSettings&,
                                     const std::vector<ProbeSelection>&);
template DynamicResult solve_dynamic(Body<double>&, const DynamicSettings&,
                                     const std::vector<ProbeSelection>&);

}  // namespace mpstopo
