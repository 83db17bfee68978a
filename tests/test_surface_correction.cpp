// What the surface correction must keep (engine issue): bulk patch exactness, symmetric pair
// factors, action = reaction, angular momentum, symmetric linearised stiffness.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>

#include "engine/model/force_evaluator.h"
#include "engine/model/tangent.h"
#include "tests/test_support.h"

using namespace mpstopo;

TEST_CASE("pair factors: 1 in the bulk, symmetric, larger than 1 at surfaces") {
  Body<double, 2> body = test::rectangle(8, 6, 0.01);
  int bulk = 0, surface = 0;
  for (std::size_t p = 0; p < body.size(); ++p)
    for (int k = 0; k < body.bonds.slots; ++k) {
      if (!body.bonds.has(k, p)) continue;
      const std::size_t q = std::size_t(body.bonds.at(k, p));
      const double g = body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + p];
      const int back = body.stencil().opposite(k);
      CHECK(g == body.bonds.pair_factor[std::size_t(back) * body.bonds.stride + q]);
      bool full = true;
      for (int l = 0; l < body.bonds.slots; ++l) full = full && body.bonds.has(l, p) && body.bonds.has(l, q);
      if (full) {
        CHECK(g == 1.0);
        ++bulk;
      } else {
        CHECK(g > 1.0);
        ++surface;
      }
    }
  CHECK(bulk > 0);
  CHECK(surface > 0);
}

TEST_CASE("with the correction: action = reaction, angular momentum, symmetric stiffness") {
  Body<double, 2> body = test::rectangle(9, 7, 0.01);
  test::randomise_state(body, 0.01, 0.2);
  evaluate_forces(body, Kinematics::finite);
  double fx = 0, fy = 0, moment = 0, scale = 0;
  for (std::size_t p = 0; p < body.size(); ++p) {
    const double x = body.x0(p) + body.particles.ux[p], y = body.y0(p) + body.particles.uy[p];
    fx += body.particles.fx[p];
    fy += body.particles.fy[p];
    moment += x * body.particles.fy[p] - y * body.particles.fx[p] + body.particles.torque[p];
    scale += std::hypot(body.particles.fx[p], body.particles.fy[p]);
  }
  CHECK(std::abs(fx) < 1e-12 * scale);
  CHECK(std::abs(fy) < 1e-12 * scale);
  CHECK(std::abs(moment) < 1e-12 * scale * 0.1);  // lever arms up to 0.1 m
  const DofMap<2> dofs = DofMap<2>::of(body.particles);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_tangent(body, Kinematics::small, dofs));
  CHECK((k - k.transpose()).cwiseAbs().maxCoeff() < 1e-12 * k.cwiseAbs().maxCoeff());
}
