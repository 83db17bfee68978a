// Dynamics: a suddenly applied tip load makes the cantilever oscillate about its static
// deflection at the first bending frequency; and the derived stability limit is the real one.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/solve/dynamic_solver.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/static_solver.h"
#include "engine/solve/time_integration.h"
#include "tests/readme_figures.h"
#include "tests/test_support.h"
#include "tools/reference/beam_theory.h"

using namespace mpstopo;

TEST_CASE("suddenly applied tip load: oscillation about the static deflection at omega_1" *
          doctest::test_suite("slow")) {
  const double depth = 0.05, length = 20 * depth, force = -2e4;
  const int n = 10;
  test::Cantilever beam = test::cantilever(length, depth, n, force);
  // The static deflection of the same model.
  Body<double, 2> statics = beam.body;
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
  // The README's figures: the frequency's error, and the bound on the mean's.
  const std::vector<test::Figure> readme =
      test::percentages(test::readme_validation_row("suddenly applied tip load"));
  REQUIRE(readme.size() == 2);
  CHECK_MESSAGE(readme[0].shows(100 * (measured / omega - 1)), "README.md says " << readme[0].value << " %");
  CHECK_MESSAGE(100 * std::abs(mean / static_tip - 1) <= readme[1].value + readme[1].half_unit,
                "README.md says " << readme[1].value << " %");
  // The engine's own first frequency (inverse iteration on its stiffness) tells the same.
  CHECK(lowest_frequency(beam.body).omega == doctest::Approx(measured).epsilon(0.01));
}

TEST_CASE("the derived stability limit is the real one: stable at 1.0, unstable at 1.1") {
  // A free lattice started with a small random state excites every mode, the fastest included.
  const auto grows = [](double factor) {
    Body<double, 2> body = test::rectangle(20, 12, 0.01);
    test::randomise_state(body, 1e-6, 1e-6);
    const double dt = factor * stable_time_step(body);
    const auto& p = body.particles;
    double start = 0, end = 0;
    for (int step = 0; step < 3000; ++step) {
      evaluate_forces(body, Kinematics::small);
      integrate_step(body, {dt, 0.0, 1.0, KernelPath::simd}, Kinematics::small);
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

TEST_CASE("damping: the tip's oscillation about the static deflection decays at the damping ratio asked") {
  // [solver] damping = zeta gives c = 2 zeta omega_1 on every dof: the first mode, which carries
  // most of a tip load's response, decays by exp(-2 pi zeta / sqrt(1 - zeta^2)) a period
  // (free vibration of a damped oscillator). Small kinematics: a linear model, so that the decay
  // is the damping's alone.
  const double depth = 0.05, length = 10 * depth, force = -2e4, zeta = 0.05;
  test::Cantilever beam = test::cantilever(length, depth, 4, force);
  Body<double, 2> statics = beam.body;
  StaticSettings ss;
  ss.kinematics = Kinematics::small;
  REQUIRE(solve_static(statics, ss).converged);
  const double static_tip = test::mean_displacement(statics, beam.tip)[1];
  const double omega = lowest_frequency(beam.body).omega;
  const double period = 2 * M_PI / omega;
  DynamicSettings ds;
  ds.kinematics = Kinematics::small;
  ds.damping_ratio = zeta;
  ds.output_interval = period / 200;
  ds.end_time = 4.2 * period;
  const DynamicResult r = solve_dynamic(beam.body, ds, {ProbeSelection{"tip", beam.tip}});
  REQUIRE(r.finished);
  CHECK(r.damping_coefficient == doctest::Approx(2 * zeta * omega).epsilon(1e-12));
  // The deflection's overshoots beyond the static one, a period apart: the largest of each period.
  std::vector<double> peaks;
  const auto& t = r.history.time;
  for (int k = 0; k < 4; ++k) {
    double peak = 0;
    for (std::size_t s = 0; s < t.size(); ++s)
      if (t[s] >= k * period && t[s] < (k + 1) * period)
        peak = std::max(peak, static_tip - r.history.displacement[s][0][1]);  // downward beyond static
    peaks.push_back(peak);
  }
  const double measured = std::log(peaks[0] / peaks[3]) / 3;  // the logarithmic decrement a period
  const double zeta_measured = measured / std::sqrt(4 * M_PI * M_PI + measured * measured);
  MESSAGE("damping ratio: asked " << zeta << ", measured from the tip's peaks " << zeta_measured << " (peaks "
                                  << peaks[0] << ", " << peaks[1] << ", " << peaks[2] << ", " << peaks[3]
                                  << " m beyond the static " << static_tip << " m)");
  // Measured 0.0497 (-0.6 %: the higher modes, damped less by c = 2 zeta omega_1, ride on the
  // peaks); held at 1.5 %.
  CHECK(zeta_measured == doctest::Approx(zeta).epsilon(0.015));
  // Without damping the same peaks do not decay.
  test::Cantilever undamped = test::cantilever(length, depth, 4, force);
  ds.damping_ratio = 0;
  const DynamicResult free = solve_dynamic(undamped.body, ds, {ProbeSelection{"tip", undamped.tip}});
  double first = 0, last = 0;
  for (std::size_t s = 0; s < free.history.time.size(); ++s) {
    const double beyond = static_tip - free.history.displacement[s][0][1];
    if (free.history.time[s] < period) first = std::max(first, beyond);
    if (free.history.time[s] >= 3 * period) last = std::max(last, beyond);
  }
  CHECK(last == doctest::Approx(first).epsilon(0.02));
}
