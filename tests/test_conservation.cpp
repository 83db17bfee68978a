// A free body (no supports, no loads) with random velocities and spins: the balances of
// momentum and energy over many steps of symplectic Euler.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "engine/model/energy.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/frequencies.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

Body<double, 2> spinning_body(std::uint32_t seed) {
  Body<double, 2> body = test::rectangle(16, 9, 0.01);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  // Velocities of 0.1 m/s and spins of 100 rad/s: strains of order 1e-4 to 1e-3.
  for (std::size_t p = 0; p < body.size(); ++p) {
    body.particles.vx[p] = 0.1 * u(rng) + 2.0;
    body.particles.vy[p] = 0.1 * u(rng) - 1.0;
    body.particles.omega[p] = 100 * u(rng) + 50;
  }
  return body;
}

// Runs `steps` steps of symplectic Euler at `factor` of the stability limit.
void run(Body<double, 2>& body, Kinematics kin, long steps, double factor, double& dt) {
  DynamicSettings s;
  s.kinematics = kin;
  dt = factor * stable_time_step(body);
  s.output_interval = dt;
  s.end_time = double(steps) * dt;
  s.time_step_factor = 1.0;  // output_interval already is one step
  const DynamicResult r = solve_dynamic(body, s, {});
  REQUIRE(r.finished);
  REQUIRE(r.steps == steps);
}

// Symplectic Euler (kick, then drift) conserves KE + U + (dt/2) v . F(x) exactly for a linear
// model, where v is the velocity that brought the particles to x. The plain KE + U oscillates
// by about omega dt / 2 in every excited mode, which is O(1) for the fastest ones.
double modified_energy(Body<double, 2>& body, Kinematics kin, double dt) {
  evaluate_forces(body, kin);
  const auto& p = body.particles;
  double vf = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    vf += p.vx[q] * p.fx[q] + p.vy[q] * p.fy[q] + p.omega[q] * p.torque[q];
  return kinetic_energy(body) + strain_energy(body, kin) + 0.5 * dt * vf;
}

}  // namespace

TEST_CASE("free body, finite kinematics: linear and angular momentum conserved to round-off") {
  Body<double, 2> body = spinning_body(7);
  const Momenta before = momenta(body);
  double dt = 0;
  run(body, Kinematics::finite, 4000, 0.5, dt);
  const Momenta after = momenta(body);
  // Scales: sum m |v| for momentum, and sum m |x||v| + I |omega| for angular momentum.
  double p_scale = 0, l_scale = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const double v = std::hypot(body.particles.vx[q], body.particles.vy[q]);
    p_scale += body.mass() * v;
    l_scale +=
        body.mass() * std::hypot(body.x0(q) + body.particles.ux[q], body.y0(q) + body.particles.uy[q]) * v +
        body.spin_inertia() * std::abs(body.particles.omega[q]);
  }
  CHECK(std::abs(after.linear[0] - before.linear[0]) < 1e-12 * p_scale);
  CHECK(std::abs(after.linear[1] - before.linear[1]) < 1e-12 * p_scale);
  CHECK(std::abs(after.angular - before.angular) < 1e-11 * l_scale);
}

TEST_CASE("free body, finite kinematics: energy drift measured and bounded") {
  Body<double, 2> body = spinning_body(11);
  // The translation of the centre of mass carries a constant share of the energy (momentum is
  // conserved), so the change is judged against the rest: deformation, spin and rotation.
  const Momenta m = momenta(body);
  const double mass = body.mass() * double(body.size());
  const double translation = 0.5 * (m.linear[0] * m.linear[0] + m.linear[1] * m.linear[1]) / mass;
  double dt = 0;
  run(body, Kinematics::finite, 1, 0.5, dt);  // sets dt; one step
  const double e0 = modified_energy(body, Kinematics::finite, dt);
  double worst = 0;
  for (int block = 0; block < 20; ++block) {
    run(body, Kinematics::finite, 500, 0.5, dt);
    worst =
        std::max(worst, std::abs(modified_energy(body, Kinematics::finite, dt) - e0) / (e0 - translation));
  }
  MESSAGE(
      "largest change of the modified energy, relative to all but the translation, over "
      "10000 steps at 0.5 x the stability limit: "
      << worst);
  // Exact for the linear model (next test); the paper's finite-kinematics forces are not
  // exactly the gradient of an energy (the hydrostatic term of (11)), which leaves a drift of
  // order strain^2. Measured about 1e-5 here.
  CHECK(worst < 1e-4);
}

TEST_CASE("free body, small kinematics: the modified energy of symplectic Euler is exact") {
  Body<double, 2> body = spinning_body(3);
  for (std::size_t q = 0; q < body.size(); ++q) {  // no rigid drift: the linear model is not objective
    body.particles.vx[q] -= 2.0;
    body.particles.vy[q] += 1.0;
    body.particles.omega[q] -= 50;
  }
  double dt = 0;
  run(body, Kinematics::small, 1, 0.8, dt);  // sets dt; one step
  const double e0 = modified_energy(body, Kinematics::small, dt);
  const Momenta m0 = momenta(body);
  run(body, Kinematics::small, 3000, 0.8, dt);
  const double e1 = modified_energy(body, Kinematics::small, dt);
  const Momenta m1 = momenta(body);
  MESSAGE("modified energy relative change over 3000 steps: " << e1 / e0 - 1);
  // Round-off only (measured 8e-15 over 3000 steps): a modified energy that drifts fails.
  CHECK(e1 == doctest::Approx(e0).epsilon(1e-13));
  double p_scale = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    p_scale += body.mass() * std::hypot(body.particles.vx[q], body.particles.vy[q]);
  CHECK(std::abs(m1.linear[0] - m0.linear[0]) < 1e-12 * p_scale);
  CHECK(std::abs(m1.linear[1] - m0.linear[1]) < 1e-12 * p_scale);
}
