// The small-deflection cantilever against closed-form beam theory and an independent
// finite-element solution (CalculiX), with and without the surface correction.
//
// Beam L = 1, H = 0.1, tip force P on the last column. The load acts at the particles of that
// column, x_c = L - l0/2, and the probe averages them: the reference is a cantilever of length
// x_c loaded at its tip (Timoshenko, kappa = 5/6), and a finite-element model of the same cells
// with the same load spread over the last cell.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "engine/solve/static_solver.h"
#include "tests/test_support.h"
#include "tools/calculix/calculix_model.h"
#include "tools/reference/beam_theory.h"

using namespace mpstopo;

namespace {

constexpr double length = 1.0, depth = 0.1, force = -1e5;

double model_deflection(int n, SurfaceCorrection c, PlaneModel plane) {
  test::Cantilever beam = test::cantilever(length, depth, n, force, c, plane);
  StaticSettings s;
  s.kinematics = Kinematics::small;
  const StaticResult r = solve_static(beam.body, s);
  REQUIRE(r.converged);
  return test::mean_displacement(beam.body, beam.tip)[1];
}

double timoshenko(int n, PlaneModel plane) {
  const Material m = test::steel_like(plane);
  const reference::BeamSection section{m.bending_modulus(), m.shear_modulus(), depth};
  return reference::timoshenko_tip_deflection(section, length - 0.5 * depth / n, force);
}

double error_vs_timoshenko(int n, SurfaceCorrection c, PlaneModel plane) {
  return model_deflection(n, c, plane) / timoshenko(n, plane) - 1;
}

}  // namespace

TEST_CASE(
    "cantilever, default surface correction: within 4 % at 10 and 2 % at 20 particles, "
    "error falling with resolution") {
  for (PlaneModel plane : {PlaneModel::strain, PlaneModel::stress}) {
    const double e5 = error_vs_timoshenko(5, SurfaceCorrection::directional, plane);
    const double e10 = error_vs_timoshenko(10, SurfaceCorrection::directional, plane);
    const double e20 = error_vs_timoshenko(20, SurfaceCorrection::directional, plane);
    MESSAGE("plane " << (plane == PlaneModel::strain ? "strain" : "stress")
                     << ": error vs Timoshenko at 5/10/20 particles through the depth: " << 100 * e5
                     << " % / " << 100 * e10 << " % / " << 100 * e20 << " %");
    // The engine issue's targets (4 % and 2 %), and twice the errors measured (plane strain 1.35 %
    // and -0.26 %, plane stress 3.0 % and 0.71 %), so that a twofold loss of accuracy fails.
    const bool strain = plane == PlaneModel::strain;
    CHECK(std::abs(e10) < (strain ? 0.027 : 0.04));
    CHECK(std::abs(e20) < (strain ? 0.0052 : 0.0143));
    CHECK(std::abs(e5) > std::abs(e10));
    CHECK(std::abs(e10) > std::abs(e20));
  }
}

TEST_CASE("cantilever, surface_correction = none: first-order error (too soft near surfaces)") {
  const double e5 = error_vs_timoshenko(5, SurfaceCorrection::none, PlaneModel::strain);
  const double e10 = error_vs_timoshenko(10, SurfaceCorrection::none, PlaneModel::strain);
  const double e20 = error_vs_timoshenko(20, SurfaceCorrection::none, PlaneModel::strain);
  MESSAGE("uncorrected error at 5/10/20: " << 100 * e5 << " % / " << 100 * e10 << " % / " << 100 * e20
                                           << " %");
  // The seed model is softer than the continuum (missing bonds), by about 20 % / 10 % / 4.5 %.
  CHECK(e20 > 0.03);
  // First order in l0 / H: halving l0 halves the error (2 within the second-order part).
  CHECK(e5 / e10 == doctest::Approx(2.0).epsilon(0.2));
  CHECK(e10 / e20 == doctest::Approx(2.0).epsilon(0.2));
}

TEST_CASE("cantilever against CalculiX (8-node plane elements on the same cells)") {
  REQUIRE_MESSAGE(calculix::available(), "CalculiX (ccx) is needed: run tools/setup.sh");
  for (PlaneModel plane : {PlaneModel::strain, PlaneModel::stress}) {
    const int n = 10;
    test::Cantilever beam = test::cantilever(length, depth, n, force, SurfaceCorrection::directional, plane);
    calculix::Model fe;
    fe.spacing = beam.spacing;
    fe.young_modulus = 100e9;
    fe.poisson_ratio = 0.3;
    fe.plane_stress = plane == PlaneModel::stress;
    fe.subdivisions = 2;
    for (std::size_t p = 0; p < beam.body.size(); ++p) {
      const calculix::Cell c{beam.body.particles.i[p], beam.body.particles.j[p]};
      fe.cells.push_back(c);
      if (beam.body.x0(p) < 0) fe.fixed_cells.push_back(c);
    }
    for (std::size_t p : beam.tip) {
      const calculix::Cell c{beam.body.particles.i[p], beam.body.particles.j[p]};
      fe.loads.push_back({c, 0.0, force / double(beam.tip.size())});
      fe.probes.push_back(c);
    }
    // One folder per process: test runs at the same time (two builds' suites) must not share
    // CalculiX's files.
    const auto dir =
        std::filesystem::temp_directory_path() / ("mpstopo_test_calculix_" + std::to_string(::getpid()));
    const calculix::Result ref =
        calculix::solve(fe, dir, plane == PlaneModel::strain ? "cantilever_e" : "cantilever_s");
    double fe_tip = 0;
    for (const auto& u : ref.probe_displacement) fe_tip += u[1] / double(ref.probe_displacement.size());
    std::filesystem::remove_all(dir);
    const double model = model_deflection(n, SurfaceCorrection::directional, plane);
    const double tim = timoshenko(n, plane);
    MESSAGE("plane " << (plane == PlaneModel::strain ? "strain" : "stress") << ", 10 particles: "
                     << "CalculiX " << fe_tip << ", Timoshenko " << tim << ", model " << model
                     << ": model error vs CalculiX " << 100 * (model / fe_tip - 1) << " %");
    // The two references agree to the shear-and-clamp detail that beam theory leaves out.
    CHECK(tim / fe_tip == doctest::Approx(1.0).epsilon(0.006));
    // The engine issue's target at 10 particles through the depth.
    CHECK(std::abs(model / fe_tip - 1) < 0.04);
  }
}
