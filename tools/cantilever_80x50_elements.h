// The 80 x 50 cantilever of scenes/cantilever_80x50.toml as elements no particle model wrote, for
// judging its designs the same way (tools/benchmark_80x50.cpp, tests/test_design_quality.cpp):
// one element a cell, E = 1, nu = 0.3, plane stress, unit thickness, the left edge's nodes
// clamped, a unit load down at the middle node of the right edge. Cell (i, j) is
// solid[j * 80 + i].
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tools/calculix/calculix_model.h"
#include "tools/reference/simp.h"

namespace mpstopo::cantilever_80x50 {

constexpr int nx = 80, ny = 50;

// The problem for the SIMP reference (tools/reference/simp.h), its default filter radius.
inline reference::SimpProblem<2> simp_problem() {
  reference::SimpProblem<2> p;
  p.nx = nx;
  p.ny = ny;
  for (int j = 0; j <= ny; ++j) p.clamped_nodes.push_back({0, j});
  p.point_loads.push_back({{nx, ny / 2}, {0.0, -1.0}});
  return p;
}

// F.u of the unit load on the solid cells as CalculiX's CPS4 elements, run in `dir` as `name`.
inline double calculix_compliance(const std::vector<bool>& solid, const std::filesystem::path& dir,
                                  const std::string& name) {
  calculix::Model m;
  m.spacing = 1;
  m.young_modulus = 1;
  m.poisson_ratio = 0.3;
  m.plane_stress = true;
  m.subdivisions = 1;
  m.linear_elements = true;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (solid[std::size_t(j * nx + i)]) m.cells.push_back({i, j});
  for (int j = 0; j <= ny; ++j) m.fixed_corners[{0, j}] = {true, true};
  m.corner_loads[{nx, ny / 2}] = {0.0, -1.0};
  const calculix::Result r = calculix::solve(m, dir, name);
  return -r.corner_displacement.at({nx, ny / 2})[1];
}

}  // namespace mpstopo::cantilever_80x50
