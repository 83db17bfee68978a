// Dynamics: a suddenly applied tip load makes the cantilever oscillate about its static
// deflection at the first bending frequency; and the derived stability limit is the real one.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/solve/dynamic_solver.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/static_solver.h"
#include "engine/solve/time_integration.h"
#include "tests/test_support.h"
#include "tools/reference/beam_theory.h"

using namespace mpstopo;

TEST_CASE("suddenly applied tip load: oscillation about the static deflection at omega_1" *
          doctest::test_suite("slow")) {
  const double depth = 0.05, length = 20 * depth, force = -2e4;
  const int n = 10;
  test::Cantilever beam = test::cantilever(length, depth, n, force);
  // The static deflection of the same model.
  Body<double> statics = beam.body;
  StaticSettings ss;
  ss.kinematics = Kinematics::finite;
  REQUIRE(solve_static(statics, ss).converged);
  const double static_tip = test::mean_displacement(statics, beam.tip)[1];

  const Material m = test::steel_like();
  const reference::BeamSection section{m.bending_modulus(), m.shear_modulus(), depth};
  const double omega = reference::euler_bernoulli_first_frequency(section, m.density, length);
  const double period = 2 * M_PI / omega;
  DynamicSettings ds;
  ds.kinematics = Kinematics::finite;
  ds.time_step_factor = 0.9;
  ds.output_interval = period / 400;
  ds.end_time = 2.25 * period;
  ProbeSelection tip{"tip", beam.tip};
  const DynamicResult r = solve_dynamic(beam.body, ds, {tip});
  REQUIRE(r.finished);
  // Upward crossings of the static deflection, interpolated between samples.
  std::vector<double> crossings;
  const auto& t = r.history.time;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double a = r.history.displacement[k - 1][0][1] - static_tip;
    const double b = r.history.displacement[k][0][1] - static_tip;
    if (a < 0 && b >= 0) crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b));
  }
  REQUIRE(crossings.size() >= 2);
  const double measured = 2 * M_PI * double(crossings.size() - 1) / (crossings.back() - crossings.front());
  // The mean over whole periods between the first and last crossing.
  double sum = 0;
  int count = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= crossings.front() && t[k] < crossings.back()) {
      sum += r.history.displacement[k][0][1];
      ++count;
    }
  const double mean = sum / count;
  MESSAGE("omega_1: measured " << measured << " rad/s, Euler-Bernoulli " << omega << " rad/s (error "
                               << 100 * (measured / omega - 1) << " %); mean deflection " << mean
                               << " m, static " << static_tip << " m; " << r.steps << " steps of "
                               << r.time_step << " s");
  // Twice the error measured (-0.25 %; the engine issue asked for 3 %); the mean sits on the
  // static deflection to the higher modes' share of the response.
  CHECK(measured == doctest::Approx(omega).epsilon(0.005));
  CHECK(mean == doctest::Approx(static_tip).epsilon(0.03));
  // The engine's own first frequency (inverse iteration on its stiffness) tells the same.
  CHECK(lowest_frequency(beam.body).omega == doctest::Approx(measured).epsilon(0.01));
}

TEST_CASE("the derived stability limit is the real one: stable at 1.0, unstable at 1.1") {
  // A free lattice started with a small random state excites every mode, the fastest included.
  const auto grows = [](double factor) {
    Body<double> body = test::rectangle(20, 12, 0.01);
    test::randomise_state(body, 1e-6, 1e-6);
    const double dt = factor * stable_time_step(body);
    const auto& p = body.particles;
    double start = 0, end = 0;
    for (int step = 0; step < 3000; ++step) {
      evaluate_forces(body, Kinematics::small);
      integrate_step(body, {dt, 0.0, 1.0, KernelPath::simd});
      double amplitude = 0;
      for (std::size_t q = 0; q < body.size(); ++q) {
        if (!std::isfinite(p.theta[q])) return HUGE_VAL;  // overflowed: unbounded growth
        amplitude = std::max(amplitude, std::abs(p.theta[q]));
      }
      (step == 0 ? start : end) = amplitude;
    }
    return end / start;
  };
  const double at_limit = grows(1.0), above = grows(1.1);
  MESSAGE("amplitude growth over 3000 steps: " << at_limit << " at 1.0 x limit, " << above << " at 1.1 x");
  CHECK(at_limit < 10);  // bounded: symplectic Euler below its limit
  CHECK(above > 1e6);    // exponential growth above it
}
