#include "tools/cantilever_3d_comparison.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/conditions.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/blas_threads.h"
#include "tools/calculix/calculix_model.h"
#include "tools/reference/simp.h"

namespace mpstopo::study {

namespace {

constexpr double l0 = 0.01, force = -2e4;

// The tests' material (tests/test_support.h).
Material steel_like() {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  m.thickness = 1;
  m.plane = PlaneModel::strain;
  return m;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CalculiX's compliance of a design (cells (i, j, k), 0 <= i < nx): a layer of held cells at i = -1,
// the load shared by the cells of the free end's lowest row, F.u there.
double calculix_compliance(int nx, int ny, int nz, const std::vector<calculix::SolidCell>& design,
                           const std::string& name) {
  const Material m = steel_like();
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
      std::filesystem::temp_directory_path() / ("mpstopo_cantilever_3d_" + std::to_string(::getpid()));
  const auto u = calculix::solve(fe, dir, name);
  std::filesystem::remove_all(dir);
  double c = 0;
  for (const auto& d : u) c += force / nz * d[1];
  return c;
}

}  // namespace

Cantilever3dComparison compare_cantilever_3d(int nx, int ny, int nz, double volume_fraction,
                                             double filter_cells, bool with_simp, const RuleSettings& rule) {
  Cantilever3dComparison out;
  // mpstopo: the design cells, and the held layer at i = -1 (the support, outside the mass ratio).
  auto start = std::chrono::steady_clock::now();
  Body<double, 3> body(steel_like(), l0, 2.0, SurfaceCorrection::directional);
  body.fill({-l0, 0, 0, nx * l0, ny * l0, nz * l0});
  body.rebuild_bonds();
  fix(body, Box<3>{-l0, 0, 0, 0, ny * l0, nz * l0});
  apply_force(body, Box<3>{(nx - 1) * l0, 0, 0, nx * l0, l0, nz * l0}, {0, force, 0});
  const DesignDomain domain(body, {});
  domain.mark_frozen(body);
  OptimizeSettings o;
  o.rule = rule;
  o.rule.target_mass_ratio = volume_fraction;
  o.rule.filter_radius = filter_cells * l0;  // the same radius as the reference's sensitivity filter
  StaticSettings solver;
  solver.kinematics = Kinematics::small;
  const OptimizeResult r = optimize(body, domain, o, solver);
  if (!r.converged) throw std::runtime_error("the mpstopo design did not converge: " + r.stop_reason);
  out.seconds = seconds_since(start);
  out.stages = r.history.size();
  std::vector<calculix::SolidCell> ours;
  for (std::size_t q = 0; q < body.size(); ++q)
    if (body.particles.i[q] >= 0)
      ours.push_back({body.particles.i[q], body.particles.j[q], body.particles.k[q]});
  out.cells = ours.size();
  if (!with_simp) {
    start = std::chrono::steady_clock::now();
    out.compliance = calculix_compliance(nx, ny, nz, ours, "mpstopo_3d");
    out.calculix_seconds = seconds_since(start);
    return out;
  }

  // SIMP: the same mesh of bricks, the nodes of x = 0 clamped, the load on the lower edge of the
  // free end's face (the loaded cells' lowest corners), those cells kept solid; its CHOLMOD on one
  // BLAS thread, as mpstopo's direct solves.
  limit_blas_to_one_thread();
  start = std::chrono::steady_clock::now();
  reference::SimpProblem<3> p;
  p.nx = nx, p.ny = ny, p.nz = nz;
  p.volume_fraction = volume_fraction;
  p.filter_radius = filter_cells;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j) p.clamped_nodes.push_back({0, j, k});
  for (int k = 0; k <= nz; ++k)
    p.point_loads.push_back({{nx, 0, k}, {0, (k == 0 || k == nz ? 0.5 : 1.0) / nz, 0}});
  p.passive_solid.assign(std::size_t(nx * ny * nz), 0);
  for (int k = 0; k < nz; ++k) p.passive_solid[std::size_t((k * ny + 0) * nx + nx - 1)] = 1;
  const reference::SimpResult simp = reference::solve_simp(p);
  out.simp_seconds = seconds_since(start);
  out.simp_iterations = simp.iterations;
  const std::vector<bool> solid = reference::attached_to_clamp(
      p, reference::round_to_volume(simp.density, std::size_t(volume_fraction * nx * ny * nz + 0.5)));
  std::vector<calculix::SolidCell> theirs;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (solid[std::size_t((k * ny + j) * nx + i)]) theirs.push_back({i, j, k});

  start = std::chrono::steady_clock::now();
  out.compliance = calculix_compliance(nx, ny, nz, ours, "mpstopo_3d");
  out.simp_compliance = calculix_compliance(nx, ny, nz, theirs, "simp_3d");
  out.calculix_seconds = seconds_since(start);
  out.simp_cells = theirs.size();
  // Volume-normalised: compliance times the cells, so that a design a few cells heavier gains nothing.
  out.ratio = (out.compliance * double(out.cells)) / (out.simp_compliance * double(out.simp_cells));
  return out;
}

}  // namespace mpstopo::study
