// The particle model on the cubic lattice (docs/MODEL.md, "Three dimensions") against what it must
// reproduce whatever its implementation: the stencil's counts, the linear-elastic stress of a
// uniform strain, the balance of forces and moments, objectivity under a large rigid rotation, the
// 2D model for a planar state, and the SIMD kernels against their scalar twins.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "engine/model/force_evaluator.h"
#include "engine/model/simd_dispatch.h"
#include "engine/solve/time_integration.h"
#include "kernels/force_kernels_scalar.h"
#include "tests/test_support_3d.h"

using namespace mpstopo;

namespace {

using Vec = Eigen::Vector3d;

Vec force_of(const Particles<double, 3>& p, std::size_t q) { return {p.fx[q], p.fy[q], p.fz[q]}; }
Vec torque_of(const Particles<double, 3>& p, std::size_t q) { return {p.mx[q], p.my[q], p.mz[q]}; }
Vec position_of(const Body<double, 3>& b, std::size_t q) {
  return {b.x0(q) + b.particles.ux[q], b.y0(q) + b.particles.uy[q], b.z0(q) + b.particles.uz[q]};
}

}  // namespace

TEST_CASE(
    "the cubic stencil at re = 2 l0 has the 26 neighbours and n0 = 6 + 12 (sqrt 2 - 1) + 8 (2 / sqrt 3 - 1)") {
  const LatticeStencil s(2.0, 3);
  CHECK(s.size() == 26);
  CHECK(s.dimension() == 3);
  const double n0 = 6 * 1.0 + 12 * (2 / std::sqrt(2.0) - 1) + 8 * (2 / std::sqrt(3.0) - 1);
  CHECK(s.n0() == doctest::Approx(n0).epsilon(1e-14));
  for (int k = 0; k < s.size(); ++k) {
    const LatticeOffset o = s.offset(k), r = s.offset(s.opposite(k));
    CHECK((r.di == -o.di && r.dj == -o.dj && r.dk == -o.dk));
    CHECK(s.slot_of(o.di, o.dj, o.dk) == k);
  }
  // The 2D stencil is the dk = 0 plane, in its own order.
  const LatticeStencil plane(2.0);
  CHECK(plane.size() == 8);
  CHECK(plane.n0() == doctest::Approx(4 + 4 * (std::sqrt(2.0) - 1)).epsilon(1e-14));
  // The second moment sum w e (x) e is isotropic, n0 / 3 I: what makes the model's stress that of
  // an isotropic solid.
  double m[3][3] = {};
  for (int k = 0; k < s.size(); ++k) {
    const double e[3] = {s.offset(k).di / s.distance(k), s.offset(k).dj / s.distance(k),
                         s.offset(k).dk / s.distance(k)};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) m[a][b] += s.weight(k) * e[a] * e[b];
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) CHECK(m[a][b] == doctest::Approx(a == b ? n0 / 3 : 0).scale(n0));
}

TEST_CASE(
    "3D uniform strain: an interior particle carries the virial stress lambda tr(eps) I + 2 mu eps exactly") {
  // A symmetric strain, no rotation: u = eps X. Particles two cells inside every face have all of
  // their bonds and all of their neighbours' bonds, so they see the bulk model alone.
  const double e[3][3] = {{1.0e-3, 0.4e-3, -0.3e-3}, {0.4e-3, -0.6e-3, 0.2e-3}, {-0.3e-3, 0.2e-3, 0.5e-3}};
  for (const Kinematics kin : {Kinematics::small, Kinematics::finite}) {
    Body<double, 3> body = test::block(7, 7, 7);
    auto& p = body.particles;
    for (std::size_t q = 0; q < body.size(); ++q) {
      const double x[3] = {body.x0(q), body.y0(q), body.z0(q)};
      p.ux[q] = e[0][0] * x[0] + e[0][1] * x[1] + e[0][2] * x[2];
      p.uy[q] = e[1][0] * x[0] + e[1][1] * x[1] + e[1][2] * x[2];
      p.uz[q] = e[2][0] * x[0] + e[2][1] * x[1] + e[2][2] * x[2];
    }
    evaluate_quaternions(p);
    evaluate_forces(body, kin);
    const Material& mat = body.material();
    const double lambda = mat.solid_lame_lambda(), mu = mat.shear_modulus();
    const double trace = e[0][0] + e[1][1] + e[2][2];
    const std::size_t centre = std::size_t(body.index.find(3, 3, 3));
    const double force_scale = body.slots()[0].dev_stiffness * 1e-3 * body.spacing();
    CHECK(force_of(p, centre).norm() < 1e-9 * force_scale);
    CHECK(torque_of(p, centre).norm() < 1e-9 * force_scale * body.spacing());
    // Finite kinematics measures strain along the deformed bond: equal to second order.
    const double order = kin == Kinematics::small ? 1e-12 : 2e-3;
    CHECK(p.sigma_m[centre] == doctest::Approx(lambda * trace).epsilon(order));
    // sigma = 1 / (2 V) sum_j (kd u_ij + hyd r) (x) r over the bonds of the centre.
    double sigma[3][3] = {};
    const auto state = body.state_view();
    const auto bonds = body.bond_view();
    const double volume = std::pow(body.spacing(), 3);
    for (int k = 0; k < bonds.slots; ++k) {
      const auto& c = body.slots()[std::size_t(k)];
      const std::size_t j = std::size_t(body.bonds.at(k, centre));
      const auto b = kin == Kinematics::small
                         ? kernels::scalar::bond_at<Kinematics::small>(state, c, centre, j)
                         : kernels::scalar::bond_at<Kinematics::finite>(state, c, centre, j);
      const double inv2 = kin == Kinematics::small ? c.inv_len0_2 : 1 / b.len2;
      const double hyd = (p.sigma_m[centre] + p.sigma_m[j]) * c.hydro_weight * inv2;
      const double f[3] = {c.dev_stiffness * b.ux + hyd * b.rx, c.dev_stiffness * b.uy + hyd * b.ry,
                           c.dev_stiffness * b.uz + hyd * b.rz};
      const double r[3] = {b.rx, b.ry, b.rz};
      for (int a = 0; a < 3; ++a)
        for (int d = 0; d < 3; ++d) sigma[a][d] += f[a] * r[d] / (2 * volume);
    }
    const double scale = (lambda + 2 * mu) * 1e-3;
    for (int a = 0; a < 3; ++a)
      for (int d = 0; d < 3; ++d) {
        const double expected = (a == d ? lambda * trace : 0) + 2 * mu * e[a][d];
        INFO("kinematics " << int(kin) << " sigma_" << a << d);
        CHECK(sigma[a][d] ==
              doctest::Approx(expected).scale(scale).epsilon(kin == Kinematics::small ? 1e-12 : 4e-3));
      }
  }
}

TEST_CASE("3D forces balance: sum of forces and of moments about the origin vanish for any state") {
  for (const Kinematics kin : {Kinematics::finite, Kinematics::small}) {
    Body<double, 3> body = test::block(6, 5, 4);
    test::randomise_state(body, 0.05, 0.8);
    evaluate_forces(body, kin);
    Vec force = Vec::Zero(), moment = Vec::Zero();
    double magnitude = 0;
    for (std::size_t q = 0; q < body.size(); ++q) {
      const Vec f = force_of(body.particles, q);
      force += f;
      // Small kinematics balances moments in the reference configuration.
      const Vec x =
          kin == Kinematics::finite ? position_of(body, q) : Vec(body.x0(q), body.y0(q), body.z0(q));
      moment += x.cross(f) + torque_of(body.particles, q);
      magnitude += f.norm();
    }
    INFO("kinematics " << int(kin));
    CHECK(force.norm() < 1e-13 * magnitude);
    CHECK(moment.norm() < 1e-13 * magnitude * 6 * body.spacing());
  }
}

TEST_CASE(
    "3D objectivity: a rigid rotation of 170 degrees about a skew axis turns forces and torques with it") {
  Body<double, 3> body = test::block(5, 4, 4);
  test::randomise_state(body, 0.03, 0.4);
  evaluate_forces(body, Kinematics::finite);
  const Particles<double, 3> before = body.particles;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(170.0 / 180.0 * M_PI, Vec(1, -2, 0.7).normalized()));
  const Eigen::Matrix3d r = turn.toRotationMatrix();
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const Vec x0(body.x0(q), body.y0(q), body.z0(q));
    const Vec x = r * (x0 + Vec(p.ux[q], p.uy[q], p.uz[q]));
    p.ux[q] = x[0] - x0[0], p.uy[q] = x[1] - x0[1], p.uz[q] = x[2] - x0[2];
    const Eigen::Quaterniond qi = turn * Eigen::Quaterniond(p.qw[q], p.qx[q], p.qy[q], p.qz[q]);
    p.qw[q] = qi.w(), p.qx[q] = qi.x(), p.qy[q] = qi.y(), p.qz[q] = qi.z();
  }
  evaluate_forces(body, Kinematics::finite);
  double worst_f = 0, worst_t = 0, worst_s = 0, scale_f = 0, scale_s = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    worst_f = std::max(worst_f, (force_of(p, q) - r * force_of(before, q)).norm());
    worst_t = std::max(worst_t, (torque_of(p, q) - r * torque_of(before, q)).norm());
    worst_s = std::max(worst_s, std::abs(p.sigma_m[q] - before.sigma_m[q]));
    scale_f = std::max(scale_f, force_of(before, q).norm());
    scale_s = std::max(scale_s, std::abs(before.sigma_m[q]));
  }
  CHECK(scale_f > 0);
  CHECK(worst_f < 1e-11 * scale_f);
  CHECK(worst_t < 1e-11 * scale_f * body.spacing());
  CHECK(worst_s < 1e-11 * scale_s);
}

TEST_CASE(
    "3D rigid motion: a body translated and rotated as a whole, its particles turned with it, carries nothing") {
  Body<double, 3> body = test::block(4, 4, 3);
  const Eigen::AngleAxisd turn(2.5, Vec(0.3, 0.9, -0.4).normalized());
  const Eigen::Matrix3d r = turn.toRotationMatrix();
  const Vec axis = turn.axis() * turn.angle();
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const Vec x0(body.x0(q), body.y0(q), body.z0(q));
    const Vec u = r * x0 + Vec(0.1, -0.2, 0.05) - x0;
    p.ux[q] = u[0], p.uy[q] = u[1], p.uz[q] = u[2];
    p.tx[q] = axis[0], p.ty[q] = axis[1], p.tz[q] = axis[2];
  }
  evaluate_quaternions(p);
  evaluate_forces(body, Kinematics::finite);
  const double force_scale = body.slots()[0].dev_stiffness * body.spacing();
  for (std::size_t q = 0; q < body.size(); ++q) {
    CHECK(force_of(p, q).norm() < 1e-12 * force_scale);
    CHECK(torque_of(p, q).norm() < 1e-12 * force_scale * body.spacing());
  }
}

TEST_CASE("3D bond model in a plane is the 2D model: the same u_ij, forces, torque and von Mises stress") {
  // Bonds of the z = 0 plane with rotations about z, in both kinematics, against kernels/bond_model.h.
  const LatticeStencil s(2.0, 3);
  Material mat = test::steel_like();
  const auto slots = make_slot_constants<double>(s, mat, 0.01);
  for (int k = 0; k < s.size(); ++k) {
    if (s.offset(k).dk != 0) continue;
    const auto& c = slots[std::size_t(k)];
    const double dux = 2e-4, duy = -1.3e-4, ti = 0.35, tj = 0.41;
    const auto qi = kernels::quaternion_of(0.0, 0.0, ti), qj = kernels::quaternion_of(0.0, 0.0, tj);
    const auto b3 = kernels::finite_bond(c.r0x, c.r0y, c.r0z, dux, duy, 0.0, qi, qj);
    const auto b2 = kernels::finite_bond(c.r0x, c.r0y, dux, duy, std::sin(ti / 2), 1 - std::cos(ti / 2),
                                         std::sin(tj / 2), 1 - std::cos(tj / 2));
    CHECK(b3.ux == doctest::Approx(b2.ux).scale(1e-4).epsilon(1e-12));
    CHECK(b3.uy == doctest::Approx(b2.uy).scale(1e-4).epsilon(1e-12));
    CHECK(b3.uz == doctest::Approx(0).scale(1e-16));
    kernels::BondForce3<double> f3;
    kernels::BondForce<double> f2;
    kernels::add_bond_force(b3, 2.0, 3.0, f3);
    kernels::add_bond_force(b2, 2.0, 3.0, f2);
    CHECK(f3.x == doctest::Approx(f2.x).epsilon(1e-11));
    CHECK(f3.y == doctest::Approx(f2.y).epsilon(1e-11));
    CHECK(f3.tz == doctest::Approx(f2.torque).epsilon(1e-9));
    CHECK(std::abs(f3.tx) + std::abs(f3.ty) < 1e-20);
    // Von Mises: the 2D invariant form sqrt(sx^2 + sy^2 + 3 ss^2) of (18).
    const double scale = c.bond_stress / b2.len2;
    const double stretch = kernels::stretch_times_length(b2) * scale;
    const double sx = stretch * b2.rx, sy = stretch * b2.ry;
    const double ss = kernels::shear_times_length(b2) * scale * std::sqrt(b2.len2);
    CHECK(kernels::bond_von_mises(b3, scale) ==
          doctest::Approx(std::sqrt(sx * sx + sy * sy + 3 * ss * ss)).epsilon(1e-10));
    // Small kinematics.
    const auto s3 =
        kernels::small_bond(c.r0x, c.r0y, c.r0z, c.len0_2, dux, duy, 0.0, 0.0, 0.0, 0.5 * (ti + tj));
    const auto s2 = kernels::small_bond(c.r0x, c.r0y, c.len0_2, dux, duy, 0.5 * (ti + tj));
    CHECK(s3.ux == s2.ux);
    CHECK(s3.uy == s2.uy);
  }
}

TEST_CASE("3D rotation vector to quaternion: the series and the closed form agree where they meet") {
  for (const double a : {1e-8, 0.05, 0.1999999, 0.2000001, 1.0, 3.0}) {
    const Vec axis = Vec(0.2, -0.5, 0.84).normalized() * a;
    const auto q = kernels::quaternion_of(axis[0], axis[1], axis[2]);
    const Eigen::Quaterniond ref(Eigen::AngleAxisd(a, axis.normalized()));
    CHECK(q.w == doctest::Approx(ref.w()).epsilon(1e-15));
    CHECK(q.x == doctest::Approx(ref.x()).scale(a).epsilon(1e-15));
    CHECK(q.z == doctest::Approx(ref.z()).scale(a).epsilon(1e-15));
  }
}

namespace {

template <class Real>
void compare_3d(const SimdKernels<Real>& simd, Kinematics kin, double tolerance) {
  // 9 x 7 x 5 with holes: masked bonds in every batch, and a remainder for every lane width.
  Body<Real, 3> body = test::block<Real>(9, 7, 5);
  test::randomise_state(body, 0.02, 0.3);
  const auto& scalar = kernel_table<Real>(KernelPath::scalar);
  const std::size_t n = body.size();
  Particles<Real, 3> a = body.particles, b = body.particles;
  const auto state = body.state_view();
  const auto bonds = body.bond_view();
  const int k = int(kin);
  for (auto* t : {&scalar, &simd}) {
    auto& out = t == &scalar ? a : b;
    const auto view = force_view(out);
    t->hydrostatic3[k](state, bonds, 0, n, view.sigma_m);
    t->force3[k](state, bonds, view, 0, n);
    t->von_mises3[k](state, bonds, 0, n, out.von_mises.data());
    t->quaternions(state.tx, state.ty, state.tz, 0, n, out.qw.data(), out.qx.data(), out.qy.data(),
                   out.qz.data());
  }
  const double force_scale = body.slots()[0].dev_stiffness * 0.02 * body.spacing();
  const double stress_scale = body.material().solid_lame_lambda() * 0.02;
  double worst_f = 0, worst_s = 0, worst_q = 0;
  for (std::size_t q = 0; q < n; ++q) {
    for (const auto col : {&Particles<Real, 3>::fx, &Particles<Real, 3>::fy, &Particles<Real, 3>::fz})
      worst_f = std::max(worst_f, std::abs(double((a.*col)[q]) - (b.*col)[q]));
    for (const auto col : {&Particles<Real, 3>::mx, &Particles<Real, 3>::my, &Particles<Real, 3>::mz})
      worst_f = std::max(worst_f, std::abs(double((a.*col)[q]) - (b.*col)[q]) / body.spacing());
    worst_s = std::max({worst_s, std::abs(double(a.sigma_m[q]) - b.sigma_m[q]),
                        std::abs(double(a.von_mises[q]) - b.von_mises[q])});
    for (const auto col :
         {&Particles<Real, 3>::qw, &Particles<Real, 3>::qx, &Particles<Real, 3>::qy, &Particles<Real, 3>::qz})
      worst_q = std::max(worst_q, std::abs(double((a.*col)[q]) - (b.*col)[q]));
  }
  INFO(std::string(simd.instruction_set)
       << " kinematics " << k << ": force " << worst_f / force_scale << ", stress " << worst_s / stress_scale
       << ", quaternion " << worst_q);
  CHECK(worst_f < tolerance * force_scale);
  CHECK(worst_s < tolerance * stress_scale);
  CHECK(worst_q < tolerance);
}

}  // namespace

TEST_CASE("3D SIMD kernels match their scalar twins for every instruction set and both kinematics") {
  for (const auto* t : runnable_simd_kernels<double>())
    for (const Kinematics kin : {Kinematics::finite, Kinematics::small}) compare_3d(*t, kin, 1e-12);
  // Float: the 2D kernels' bound (1e-4); measured up to 2.1e-5 (stress) and 1.3e-5 (force) with the
  // portable build's scalar twins, which have no fused multiply-add.
  for (const auto* t : runnable_simd_kernels<float>())
    for (const Kinematics kin : {Kinematics::finite, Kinematics::small}) compare_3d(*t, kin, 1e-4);
}

TEST_CASE(
    "3D integration step: the SIMD kernel matches its scalar twin, fixed unknowns held, both kinematics") {
  for (const Kinematics kin : {Kinematics::finite, Kinematics::small}) {
    Body<double, 3> a = test::block(9, 7, 5);
    test::randomise_state(a, 0.02, 0.3);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    auto& p = a.particles;
    for (std::size_t q = 0; q < a.size(); ++q) {
      p.vx[q] = u(rng), p.vy[q] = u(rng), p.vz[q] = u(rng);
      p.wx[q] = 100 * u(rng), p.wy[q] = 100 * u(rng), p.wz[q] = 100 * u(rng);
      p.load_y[q] = 1e3 * u(rng);
      if (q % 7 == 0) p.flags[q] = std::uint8_t(1u << (q % 6));  // one unknown held, each in turn
    }
    evaluate_forces(a, kin);
    Body<double, 3> b = a;
    const Particles<double, 3> before = a.particles;
    const StepSettings step{1e-6, 50.0, 0.7, KernelPath::scalar};
    integrate_step(a, step, kin);
    integrate_step(b, {step.dt, step.damping, step.load_scale, KernelPath::simd}, kin);
    double worst = 0;
    bool held = true;
    const auto columns = {&Particles<double, 3>::ux, &Particles<double, 3>::uy, &Particles<double, 3>::uz,
                          &Particles<double, 3>::vx, &Particles<double, 3>::vy, &Particles<double, 3>::vz,
                          &Particles<double, 3>::wx, &Particles<double, 3>::wy, &Particles<double, 3>::wz,
                          &Particles<double, 3>::tx, &Particles<double, 3>::ty, &Particles<double, 3>::tz,
                          &Particles<double, 3>::qw, &Particles<double, 3>::qx, &Particles<double, 3>::qy,
                          &Particles<double, 3>::qz};
    for (std::size_t q = 0; q < a.size(); ++q) {
      for (const auto c : columns)
        worst = std::max(
            worst, std::abs((a.particles.*c)[q] - (b.particles.*c)[q]) / (1 + std::abs((a.particles.*c)[q])));
      const Column<double>* velocity[6] = {&a.particles.vx, &a.particles.vy, &a.particles.vz,
                                           &a.particles.wx, &a.particles.wy, &a.particles.wz};
      for (int d = 0; d < 6; ++d)
        if (a.particles.is_fixed(q, d)) held = held && (*velocity[d])[q] == 0;
    }
    INFO("kinematics " << int(kin) << ": largest scalar/SIMD difference " << worst);
    CHECK(worst < 1e-14);
    CHECK(held);
    // The step moved the state (a test of nothing would pass too).
    CHECK(a.particles.ux[1] != before.ux[1]);
    if (kin == Kinematics::finite) CHECK(a.particles.qx[1] != before.qx[1]);
  }
}

TEST_CASE("3D forces and steps are identical for 1 and 2 threads") {
  for (const Kinematics kin : {Kinematics::finite, Kinematics::small}) {
    Body<double, 3> body = test::block(16, 12, 12);  // several parallel chunks
    test::randomise_state(body, 0.01, 0.2);
    Body<double, 3> other = body;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      evaluate_forces(body, kin);
      evaluate_von_mises(body, kin);
      integrate_step(body, {1e-7, 0, 1, KernelPath::simd}, kin);
    }
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      evaluate_forces(other, kin);
      evaluate_von_mises(other, kin);
      integrate_step(other, {1e-7, 0, 1, KernelPath::simd}, kin);
    }
    bool identical = true;
    const auto& a = body.particles;
    const auto& b = other.particles;
    for (std::size_t q = 0; q < body.size(); ++q)
      identical = identical && a.fx[q] == b.fx[q] && a.fy[q] == b.fy[q] && a.fz[q] == b.fz[q] &&
                  a.mx[q] == b.mx[q] && a.my[q] == b.my[q] && a.mz[q] == b.mz[q] &&
                  a.sigma_m[q] == b.sigma_m[q] && a.von_mises[q] == b.von_mises[q] && a.ux[q] == b.ux[q] &&
                  a.qw[q] == b.qw[q];
    CHECK(body.size() > 2 * parallel_chunk);
    CHECK(identical);
  }
}
