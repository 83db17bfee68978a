// Patch tests: a uniform strain gives zero interior force and the continuum stress; a rigid
// rotation gives zero strain and force with finite kinematics, and the known spurious strain
// with small kinematics.
#include <doctest/doctest.h>

#include <array>
#include <cmath>

#include "engine/model/force_evaluator.h"
#include "kernels/force_kernels_scalar.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

// Particles two bonds away from any surface: their neighbours' hydrostatic stress is a bulk
// value too, so nothing of the surface reaches their force.
std::vector<std::size_t> deep_interior(const Body<double, 2>& body) {
  const auto full = [&](std::size_t p) {
    for (int k = 0; k < body.bonds.slots; ++k)
      if (!body.bonds.has(k, p)) return false;
    return true;
  };
  std::vector<std::size_t> out;
  for (std::size_t p = 0; p < body.size(); ++p) {
    bool ok = full(p);
    for (int k = 0; ok && k < body.bonds.slots; ++k) ok = full(std::size_t(body.bonds.at(k, p)));
    if (ok) out.push_back(p);
  }
  return out;
}

// Virial stress of particle i, (1/2V) sum_j f_ij (x) r_ij, from the pair forces of (8)-(11):
// f_ij = g K_dev u_ij + (sigma_i + sigma_j) H r_ij / |r_ij|^2 (interior: a = 1).
template <kernels::Kinematics K>
std::array<double, 4> virial_stress(const Body<double, 2>& body, std::size_t i) {
  const auto s = body.state_view();
  const auto b = body.bond_view();
  std::array<double, 4> sigma{};  // xx, xy, yx, yy
  const double volume = body.spacing() * body.spacing() * body.material().thickness;
  for (int k = 0; k < b.slots; ++k) {
    const std::size_t at = std::size_t(k) * b.stride + i;
    const std::size_t j = std::size_t(b.neighbour[at]);
    const auto& c = b.slot[k];
    const auto bond = kernels::scalar::bond_at<K>(s, c, i, j);
    const double g = b.pair_factor[at];
    const double hyd = (body.particles.sigma_m[i] + body.particles.sigma_m[j]) * c.hydro_weight / bond.len2;
    const double fx = g * c.dev_stiffness * bond.ux + hyd * bond.rx;
    const double fy = g * c.dev_stiffness * bond.uy + hyd * bond.ry;
    sigma[0] += fx * bond.rx / (2 * volume);
    sigma[1] += fx * bond.ry / (2 * volume);
    sigma[2] += fy * bond.rx / (2 * volume);
    sigma[3] += fy * bond.ry / (2 * volume);
  }
  return sigma;
}

}  // namespace

TEST_CASE("uniform strain patch: zero interior force, virial stress = lambda tr(eps) I + 2 mu eps") {
  for (PlaneModel plane : {PlaneModel::strain, PlaneModel::stress}) {
    Body<double, 2> body = test::rectangle(12, 10, 0.01, SurfaceCorrection::directional, plane);
    const double exx = 2e-4, eyy = -1.3e-4, exy = 0.7e-4;  // symmetric: no rotation
    for (std::size_t p = 0; p < body.size(); ++p) {
      const double x = body.x0(p), y = body.y0(p);
      body.particles.ux[p] = exx * x + exy * y;
      body.particles.uy[p] = exy * x + eyy * y;
    }
    evaluate_forces(body, Kinematics::small, KernelPath::scalar);
    const auto interior = deep_interior(body);
    REQUIRE(interior.size() >= 20);
    const double mu = body.material().shear_modulus(), lambda = body.material().lame_lambda();
    const double tr = exx + eyy;
    const double expect_xx = lambda * tr + 2 * mu * exx, expect_yy = lambda * tr + 2 * mu * eyy;
    const double expect_xy = 2 * mu * exy;
    // A bond force of the same strain: the scale against which round-off is judged.
    const double bond_force = body.slots()[0].dev_stiffness * 1e-4 * body.spacing();
    for (std::size_t p : interior) {
      CHECK(std::abs(body.particles.fx[p]) < 1e-12 * bond_force);
      CHECK(std::abs(body.particles.fy[p]) < 1e-12 * bond_force);
      CHECK(std::abs(body.particles.torque[p]) < 1e-12 * bond_force * body.spacing());
      const auto s = virial_stress<Kinematics::small>(body, p);
      CHECK(s[0] == doctest::Approx(expect_xx).epsilon(1e-12));
      CHECK(s[3] == doctest::Approx(expect_yy).epsilon(1e-12));
      CHECK(s[1] == doctest::Approx(expect_xy).epsilon(1e-12));
      CHECK(s[2] == doctest::Approx(expect_xy).epsilon(1e-12));
      CHECK(body.particles.sigma_m[p] == doctest::Approx(lambda * tr).epsilon(1e-12));
    }
    // Finite kinematics: the same to first order in the strain (relative error ~ |eps|).
    evaluate_forces(body, Kinematics::finite, KernelPath::scalar);
    for (std::size_t p : interior) {
      CHECK(std::abs(body.particles.fx[p]) < 1e-9 * bond_force);
      CHECK(std::abs(body.particles.fy[p]) < 1e-9 * bond_force);
      const auto s = virial_stress<Kinematics::finite>(body, p);
      CHECK(s[0] == doctest::Approx(expect_xx).epsilon(2e-3));
      CHECK(s[3] == doctest::Approx(expect_yy).epsilon(2e-3));
      CHECK(s[1] == doctest::Approx(expect_xy).epsilon(2e-3));
    }
  }
}

TEST_CASE("rigid rotation: finite kinematics is strain-free, small kinematics is not") {
  for (double degrees : {30.0, 90.0}) {
    Body<double, 2> body = test::rectangle(9, 7, 0.01);
    const double a = degrees * M_PI / 180, c = std::cos(a), s = std::sin(a);
    for (std::size_t p = 0; p < body.size(); ++p) {
      const double x = body.x0(p) - 0.03, y = body.y0(p) - 0.02;  // about an inner point
      body.particles.ux[p] = c * x - s * y - x;
      body.particles.uy[p] = s * x + c * y - y;
      body.particles.theta[p] = a;
    }
    evaluate_forces(body, Kinematics::finite, KernelPath::scalar);
    // Forces of a unit strain on a bond, the scale for round-off.
    const double bond_force = body.slots()[0].dev_stiffness * body.spacing();
    const double stress_scale = body.material().p_wave_modulus();
    for (std::size_t p = 0; p < body.size(); ++p) {
      CHECK(std::abs(body.particles.fx[p]) < 1e-13 * bond_force);
      CHECK(std::abs(body.particles.fy[p]) < 1e-13 * bond_force);
      CHECK(std::abs(body.particles.torque[p]) < 1e-13 * bond_force * body.spacing());
      CHECK(std::abs(body.particles.sigma_m[p]) < 1e-13 * stress_scale);
    }
    // Small kinematics: the normal strain of every bond is cos(a) - 1 (about -a^2/2), so an
    // interior particle sees sigma_m = lambda d (cos a - 1): the documented limit of the model.
    evaluate_forces(body, Kinematics::small, KernelPath::scalar);
    const double lambda = body.material().lame_lambda();
    for (std::size_t p : deep_interior(body))
      CHECK(body.particles.sigma_m[p] == doctest::Approx(2 * lambda * (c - 1)).epsilon(1e-10));
  }
}
