// The quality of a 3D design, judged by elements no one here wrote: a cantilever of 24 x 12 x 12
// cells at mass ratio 0.3, mpstopo's design against the 3D SIMP reference's 0/1 design at the same
// volume (tools/reference/simp_3d.h), both as CalculiX C3D20R bricks on their cells, held and
// loaded alike.
#include <doctest/doctest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "engine/model/conditions_3d.h"
#include "engine/model/lattice_body.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "tests/test_support_3d.h"
#include "tools/calculix/calculix_model.h"
#include "tools/reference/simp.h"
#include "tools/reference/simp_3d.h"

using namespace mpstopo;

namespace {

constexpr int nx = 24, ny = 12, nz = 12;
constexpr double l0 = 0.01, force = -2e4;

// CalculiX's compliance of a design (cells (i, j, k), 0 <= i < nx): a layer of held cells at i = -1,
// the load shared by the cells of the free end's lowest row, F.u there.
double calculix_compliance(const std::vector<calculix::SolidCell>& design, const std::string& name) {
  const Material m = test::steel_like();
  calculix::SolidModel fe;
  fe.spacing = l0;
  fe.young_modulus = m.young_modulus;
  fe.poisson_ratio = m.poisson_ratio;
  fe.cells = design;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) fe.cells.push_back({-1, j, k}), fe.fixed_cells.push_back({-1, j, k});
  for (int k = 0; k < nz; ++k) {
    fe.loads.push_back({{nx - 1, 0, k}, {0, force / nz, 0}});
    fe.probes.push_back({nx - 1, 0, k});
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("mpstopo_quality_3d_" + std::to_string(::getpid()));
  const auto u = calculix::solve(fe, dir, name);
  std::filesystem::remove_all(dir);
  double c = 0;
  for (const auto& d : u) c += force / nz * d[1];
  return c;
}

}  // namespace

TEST_CASE("3D design quality: a 24 x 12 x 12 cantilever within 5 % of SIMP's by CalculiX" *
          doctest::test_suite("slow") * doctest::timeout(600)) {
  REQUIRE_MESSAGE(calculix::available(), "CalculiX (ccx) is needed: run tools/setup.sh");
  // mpstopo: the design cells, and the held layer at i = -1 (the support, outside the mass ratio).
  Body3<double> body(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  body.fill({-l0, 0, 0, nx * l0, ny * l0, nz * l0});
  body.rebuild_bonds();
  fix(body, Box3{-l0, 0, 0, 0, ny * l0, nz * l0});
  apply_force(body, Box3{(nx - 1) * l0, 0, 0, nx * l0, l0, nz * l0}, {0, force, 0});
  const DesignDomain domain(body, {});
  domain.mark_frozen(body);
  OptimizeSettings o;
  o.rule.target_mass_ratio = 0.3;
  o.rule.filter_radius = 1.5 * l0;  // the same radius as the reference's sensitivity filter (rmin)
  StaticSettings solver;
  solver.kinematics = Kinematics::small;
  const OptimizeResult r = optimize(body, domain, o, solver);
  REQUIRE(r.converged);
  std::vector<calculix::SolidCell> ours;
  for (std::size_t q = 0; q < body.size(); ++q)
    if (body.particles.i[q] >= 0)
      ours.push_back({body.particles.i[q], body.particles.j[q], body.particles.k[q]});

  // SIMP: the same mesh of bricks, the nodes of x = 0 clamped, the load on the lower edge of the
  // free end's face (the loaded cells' lowest corners), those cells kept solid.
  reference::SimpProblem3 p;
  p.nx = nx, p.ny = ny, p.nz = nz;
  p.volume_fraction = 0.3;
  p.filter_radius = 1.5;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j) p.clamped_nodes.push_back({0, j, k});
  for (int k = 0; k <= nz; ++k)
    p.point_loads.push_back({{nx, 0, k}, {0, (k == 0 || k == nz ? 0.5 : 1.0) / nz, 0}});
  p.passive_solid.assign(std::size_t(nx * ny * nz), 0);
  for (int k = 0; k < nz; ++k) p.passive_solid[std::size_t((k * ny + 0) * nx + nx - 1)] = 1;
  const reference::SimpResult3 simp = reference::solve_simp(p);
  const std::size_t cells = ours.size();
  const std::vector<bool> solid = reference::attached_to_clamp(
      p, reference::round_to_volume(simp.density, std::size_t(0.3 * nx * ny * nz + 0.5)));
  std::vector<calculix::SolidCell> theirs;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (solid[std::size_t((k * ny + j) * nx + i)]) theirs.push_back({i, j, k});

  const double c_ours = calculix_compliance(ours, "mpstopo_3d");
  const double c_theirs = calculix_compliance(theirs, "simp_3d");
  // Volume-normalised: compliance times the cells, so that a design a few cells heavier gains nothing.
  const double ratio = (c_ours * double(cells)) / (c_theirs * double(theirs.size()));
  MESSAGE("3D cantilever 24 x 12 x 12, mass 0.3: mpstopo "
          << cells << " cells, CalculiX compliance " << c_ours << " J (" << r.history.size()
          << " stages); SIMP " << theirs.size() << " cells, " << c_theirs << " J (" << simp.iterations
          << " iterations); ratio " << ratio);
  // The bound: mpstopo's volume-normalised compliance within 5 % of SIMP's 0/1 design
  // (measured: 3.5 % above it, 38 stages against 69 iterations).
  CHECK(ratio < 1.05);
}
