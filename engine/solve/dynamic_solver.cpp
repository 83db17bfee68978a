#include "engine/solve/dynamic_solver.h"

#include <chrono>
#include <cmath>

#include "engine/model/conditions.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/time_integration.h"

namespace mpstopo {
namespace {

// A probe's mean displacement as three components (z = 0 on the square lattice).
template <class Real, int Dimension>
std::array<double, 3> displacement_of(const Body<Real, Dimension>& body, const ProbeSelection& probe) {
  const auto d = probe_displacement(body, probe);
  if constexpr (Dimension == 3)
    return d;
  else
    return {d[0], d[1], 0};
}

template <class Real, int Dimension>
bool state_finite(const Body<Real, Dimension>& body) {
  const auto& p = body.particles;
  bool ok = true;
  for (std::size_t q = 0; q < body.size() && ok; ++q) {
    if constexpr (Dimension == 3)
      ok = std::isfinite(p.ux[q]) && std::isfinite(p.uy[q]) && std::isfinite(p.uz[q]) &&
           std::isfinite(p.qw[q]) && std::isfinite(p.tx[q]) && std::isfinite(p.ty[q]) &&
           std::isfinite(p.tz[q]);
    else
      ok = std::isfinite(p.ux[q]) && std::isfinite(p.uy[q]) && std::isfinite(p.theta[q]);
  }
  return ok;
}

// The rotation a run integrates, from and back to the state's columns: under finite kinematics
// on the cubic lattice, the quaternions.
template <class Real, int Dimension>
void begin_rotations(Body<Real, Dimension>& body, const DynamicSettings& s) {
  if constexpr (Dimension == 3)
    if (s.kinematics == Kinematics::finite) evaluate_quaternions(body.particles, s.kernel);
}
template <class Real, int Dimension>
void end_rotations(Body<Real, Dimension>& body, const DynamicSettings& s) {
  if constexpr (Dimension == 3)
    if (s.kinematics == Kinematics::finite) rotation_vectors_from_quaternions(body.particles);
}

}  // namespace

template <class Real, int Dimension>
DynamicResult solve_dynamic(Body<Real, Dimension>& body, const DynamicSettings& s,
                            const std::vector<ProbeSelection>& probes) {
  validate(s);
  const auto start = std::chrono::steady_clock::now();
  DynamicResult result;
  result.history.components = Dimension;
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
      row.push_back(displacement_of(body, probe));
      for (const double v : row.back()) finite = finite && std::isfinite(v);
    }
    return finite;
  };
  begin_rotations(body, s);
  sample(0);
  for (long long k = 1; k <= samples; ++k) {
    const bool last_partial = partial && k == samples;
    const long long steps = last_partial ? std::max(1LL, (long long)std::ceil(rest / dt)) : per_sample;
    const StepSettings step{last_partial ? rest / double(steps) : dt, result.damping_coefficient, 1.0,
                            s.kernel};
    for (long long n = 0; n < steps; ++n) {
      evaluate_forces(body, s.kinematics, s.kernel);
      integrate_step(body, step, s.kinematics);
      ++result.steps;
    }
    const double t = last_partial ? s.end_time : double(k) * s.output_interval;
    if (!sample(t) || !state_finite(body)) {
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
  end_rotations(body, s);
  result.finished = result.failure.empty();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

template DynamicResult solve_dynamic(Body<float, 2>&, const DynamicSettings&,
                                     const std::vector<ProbeSelection>&);
template DynamicResult solve_dynamic(Body<double, 2>&, const DynamicSettings&,
                                     const std::vector<ProbeSelection>&);
template DynamicResult solve_dynamic(Body<float, 3>&, const DynamicSettings&,
                                     const std::vector<ProbeSelection>&);
template DynamicResult solve_dynamic(Body<double, 3>&, const DynamicSettings&,
                                     const std::vector<ProbeSelection>&);

}  // namespace mpstopo
