// The SIMD kernels against their scalar twins, and thread-count independence.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "engine/model/force_evaluator.h"
#include "engine/model/simd_dispatch.h"
#include "engine/solve/time_integration.h"
#include "kernels/force_kernels_simd.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

// A body with holes, so that masked (missing) bonds occur in every batch; 37 x 23 particles
// leave a remainder for the scalar tail of every lane width.
template <class Real>
Body<Real, 2> holey_body(double influence_radius = 2.0) {
  Body<Real, 2> body = test::rectangle<Real>(37, 23, 0.01, SurfaceCorrection::directional, PlaneModel::strain,
                                             influence_radius);
  std::vector<bool> keep(body.size(), true);
  for (std::size_t p = 0; p < body.size(); ++p) {
    const int i = body.particles.i[p], j = body.particles.j[p];
    if ((i - 10) * (i - 10) + (j - 11) * (j - 11) < 16 || (i % 7 == 3 && j % 5 == 2)) keep[p] = false;
  }
  body.particles.compact(keep);
  body.rebuild_bonds();
  test::randomise_state(body, 0.02, 0.3);
  return body;
}

template <class Real>
void compare(Kinematics kin, double tolerance, double influence_radius = 2.0) {
  Body<Real, 2> a = holey_body<Real>(influence_radius);
  Body<Real, 2> b = a;
  evaluate_forces(a, kin, KernelPath::scalar);
  evaluate_forces(b, kin, KernelPath::simd);
  // Forces are sums of bond terms of either sign; judge each against the sum of magnitudes of
  // a particle's terms, which scales like the largest bond force.
  const double force_scale = a.slots()[0].dev_stiffness * 0.02 * a.spacing();
  double worst_f = 0, worst_s = 0;
  for (std::size_t p = 0; p < a.size(); ++p) {
    worst_f = std::max({worst_f, std::abs(double(a.particles.fx[p]) - b.particles.fx[p]),
                        std::abs(double(a.particles.fy[p]) - b.particles.fy[p]),
                        std::abs(double(a.particles.torque[p]) - b.particles.torque[p]) / a.spacing()});
    worst_s = std::max(worst_s, std::abs(double(a.particles.sigma_m[p]) - b.particles.sigma_m[p]));
  }
  const double stress_scale = a.material().lame_lambda() * 0.02;
  INFO("largest scalar/SIMD difference: force " << worst_f / force_scale << ", stress "
                                                << worst_s / stress_scale << " (relative)");
  CHECK(worst_f < tolerance * force_scale);
  CHECK(worst_s < tolerance * stress_scale);
}

}  // namespace

TEST_CASE("SIMD kernels agree with the scalar twins") {
  // Tolerances: a few hundred roundings of the working precision; the two paths differ only
  // in fused multiply-adds and the order of sin evaluations.
  compare<double>(Kinematics::finite, 1e-12);
  compare<double>(Kinematics::small, 1e-12);
  compare<float>(Kinematics::finite, 1e-4);
  compare<float>(Kinematics::small, 1e-4);
}

TEST_CASE("SIMD kernels agree with the scalar twins on a wide stencil (no batch masks)") {
  // re = 4 l0 has more than 32 slots: the bond table keeps no batch masks, and the SIMD kernels
  // test contiguity on the indices themselves.
  Body<double, 2> probe = holey_body<double>(4.0);
  REQUIRE(probe.stencil().size() > 32);
  REQUIRE(probe.bonds.runs.empty());
  compare<double>(Kinematics::finite, 1e-12, 4.0);
  compare<double>(Kinematics::small, 1e-12, 4.0);
}

TEST_CASE("SIMD integration and von Mises agree with the scalar twins") {
  Body<double, 2> a = holey_body<double>();
  for (std::size_t p = 0; p < a.size(); p += 5) a.particles.flags[p] = std::uint8_t(p % 8);  // fixed dofs
  evaluate_forces(a, Kinematics::finite);
  Body<double, 2> b = a;
  integrate_step(a, {1e-7, 300.0, 0.7, KernelPath::scalar}, Kinematics::finite);
  integrate_step(b, {1e-7, 300.0, 0.7, KernelPath::simd}, Kinematics::finite);
  double worst = 0, scale = 0;
  for (std::size_t p = 0; p < a.size(); ++p) {
    worst = std::max({worst, std::abs(a.particles.vx[p] - b.particles.vx[p]),
                      std::abs(a.particles.vy[p] - b.particles.vy[p]),
                      std::abs(a.particles.omega[p] - b.particles.omega[p]) * a.spacing()});
    scale = std::max(scale, std::abs(a.particles.vx[p]));
    for (int dof = 0; dof < 3; ++dof)
      if (a.particles.is_fixed(p, dof)) {
        const double v = dof == 0 ? b.particles.vx[p] : dof == 1 ? b.particles.vy[p] : b.particles.omega[p];
        CHECK(v == 0.0);
      }
  }
  CHECK(worst < 1e-13 * scale);
  for (Kinematics kin : {Kinematics::finite, Kinematics::small})
    for (const double cross : {0.0, 1.0}) {  // (18) invariant, and as printed
      evaluate_forces(a, kin);               // half angles of the state
      std::vector<double> vm_scalar(a.size()), vm_simd(a.size());
      kin == Kinematics::finite ? kernels::scalar::von_mises_pass<Kinematics::finite>(
                                      a.state_view(), a.bond_view(), 0, a.size(), cross, vm_scalar.data())
                                : kernels::scalar::von_mises_pass<Kinematics::small>(
                                      a.state_view(), a.bond_view(), 0, a.size(), cross, vm_scalar.data());
      kin == Kinematics::finite ? kernels::simd::von_mises_pass<Kinematics::finite>(
                                      a.state_view(), a.bond_view(), 0, a.size(), cross, vm_simd.data())
                                : kernels::simd::von_mises_pass<Kinematics::small>(
                                      a.state_view(), a.bond_view(), 0, a.size(), cross, vm_simd.data());
      double vm_worst = 0, vm_scale = 0;
      for (std::size_t p = 0; p < a.size(); ++p) {
        vm_worst = std::max(vm_worst, std::abs(vm_scalar[p] - vm_simd[p]));
        vm_scale = std::max(vm_scale, vm_scalar[p]);
      }
      CHECK(vm_worst < 1e-12 * vm_scale);
    }
}

namespace {

// The passes of one instruction set's table over a whole body, into the body's columns.
template <class Real>
void evaluate_with(const SimdKernels<Real>& k, Body<Real, 2>& body, Kinematics kin, Real cross) {
  auto& p = body.particles;
  const std::size_t n = body.size();
  const int kk = int(kin);
  if (kin == Kinematics::finite) k.half_angles(p.theta.data(), 0, n, p.half_sin.data(), p.half_vers.data());
  k.hydrostatic[kk](body.state_view(), body.bond_view(), 0, n, p.sigma_m.data());
  k.force[kk](body.state_view(), body.bond_view(), p.sigma_m.data(), 0, n, p.fx.data(), p.fy.data(),
              p.torque.data());
  k.von_mises[kk](body.state_view(), body.bond_view(), 0, n, cross, p.von_mises.data());
}

template <class Real>
void compare_every_instruction_set(double tolerance) {
  const auto tables = runnable_simd_kernels<Real>();
  REQUIRE(!tables.empty());
  // The engine runs the widest, unless MPSTOPO_SIMD names another.
  const char* forced = std::getenv("MPSTOPO_SIMD");
  if (forced && *forced)
    CHECK(std::string(simd_kernels<Real>().instruction_set) == forced);
  else
    CHECK(tables.front() == &simd_kernels<Real>());
  for (const SimdKernels<Real>* k : tables)
    for (Kinematics kin : {Kinematics::finite, Kinematics::small}) {
      const Real cross = kin == Kinematics::finite ? Real(1) : Real(0);  // each form of (18) once
      Body<Real, 2> a = holey_body<Real>();
      // The bond table's batch masks are for the widest kernel's lanes; a narrower one must
      // notice and test each batch itself.
      Body<Real, 2> b = a;
      evaluate_forces(a, kin, KernelPath::scalar);  // also the half angles of the state
      kin == Kinematics::finite
          ? kernels::scalar::von_mises_pass<Kinematics::finite>(a.state_view(), a.bond_view(), 0, a.size(),
                                                                cross, a.particles.von_mises.data())
          : kernels::scalar::von_mises_pass<Kinematics::small>(a.state_view(), a.bond_view(), 0, a.size(),
                                                               cross, a.particles.von_mises.data());
      evaluate_with(*k, b, kin, cross);
      const double force_scale = a.slots()[0].dev_stiffness * 0.02 * a.spacing();
      const double stress_scale = a.material().lame_lambda() * 0.02;
      double worst_f = 0, worst_s = 0, worst_vm = 0, vm_scale = 0;
      for (std::size_t p = 0; p < a.size(); ++p) {
        worst_f = std::max({worst_f, std::abs(double(a.particles.fx[p]) - b.particles.fx[p]),
                            std::abs(double(a.particles.fy[p]) - b.particles.fy[p]),
                            std::abs(double(a.particles.torque[p]) - b.particles.torque[p]) / a.spacing()});
        worst_s = std::max(worst_s, std::abs(double(a.particles.sigma_m[p]) - b.particles.sigma_m[p]));
        worst_vm = std::max(worst_vm, std::abs(double(a.particles.von_mises[p]) - b.particles.von_mises[p]));
        vm_scale = std::max(vm_scale, double(a.particles.von_mises[p]));
      }
      const std::string what = std::string(k->instruction_set) + " (" + std::to_string(k->lanes) +
                               " lanes), " + (kin == Kinematics::finite ? "finite" : "small");
      MESSAGE(what << ": force " << worst_f / force_scale << ", stress " << worst_s / stress_scale
                   << ", von Mises " << worst_vm / vm_scale << " (relative)");
      CHECK(worst_f < tolerance * force_scale);
      CHECK(worst_s < tolerance * stress_scale);
      CHECK(worst_vm < tolerance * vm_scale);
    }
}

}  // namespace

TEST_CASE("the kernels of every instruction set this processor runs agree with the scalar twins") {
  // The same tolerances as above: the instruction sets differ from the scalar twins only in
  // fused multiply-adds, refined reciprocal estimates and the order of sin evaluations.
  compare_every_instruction_set<double>(1e-12);
  compare_every_instruction_set<float>(1e-4);
}

TEST_CASE("forces are identical for 1 and 2 threads") {
  for (Kinematics kin : {Kinematics::finite, Kinematics::small}) {
    Body<double, 2> body = test::rectangle(80, 60, 0.01);  // several parallel chunks
    test::randomise_state(body, 0.01, 0.2);
    Body<double, 2> other = body;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      evaluate_forces(body, kin);
    }
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      evaluate_forces(other, kin);
    }
    bool identical = true;
    for (std::size_t p = 0; p < body.size(); ++p)
      identical = identical && body.particles.fx[p] == other.particles.fx[p] &&
                  body.particles.fy[p] == other.particles.fy[p] &&
                  body.particles.torque[p] == other.particles.torque[p] &&
                  body.particles.sigma_m[p] == other.particles.sigma_m[p];
    CHECK(identical);
  }
}
