// Measures candidate surface corrections on the linear cantilever (L = 1, H = 0.1, plane strain,
// clamp = two fixed columns at x < 0, tip load on the last column) against Timoshenko beam
// theory, at several particle counts through the depth. Used to choose the default of
// [lattice] surface_correction; prints a table.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/surface_correction.h"
#include "engine/solve/static_solver.h"

using namespace mpstopo;

namespace {

double tip_deflection(int depth_particles, const CorrectionRecipe& recipe, PlaneModel plane,
                      double length_over_depth) {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  m.plane = plane;
  const double h = 0.1, length = length_over_depth * h, l0 = h / depth_particles;
  Body<double, 2> body(m, l0, 2.0, SurfaceCorrection::none);
  body.fill({{-2 * l0, 0, length, h}});
  body.rebuild_bonds();
  apply_surface_correction(recipe, body.stencil(), body.particles, body.bonds);
  const double load = -1e5;
  std::vector<std::size_t> tip;
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (body.x0(p) < 0) body.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
    if (body.x0(p) > length - l0) tip.push_back(p);
  }
  for (std::size_t p : tip) body.particles.load_y[p] = load / double(tip.size());
  StaticSettings s;
  s.kinematics = Kinematics::small;
  const StaticResult r = solve_static(body, s);
  if (!r.converged) std::printf("not converged: %s\n", r.failure.c_str());
  double sum = 0;
  for (std::size_t p : tip) sum += body.particles.uy[p];
  return sum / double(tip.size());
}

// Timoshenko deflection of the loaded column. The load acts on the particles of the last column,
// at x_c = L - l0/2 (the resultant of a load spread over the last cell), and the probe measures
// those particles: the reference is a cantilever of length x_c loaded at its tip.
double timoshenko(PlaneModel plane, double length_over_depth, int depth_particles) {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.plane = plane;
  const double h = 0.1, length = length_over_depth * h, p = -1e5;
  const double inertia = h * h * h / 12, area = h;
  const double kappa = 5.0 / 6.0;
  const double x = length - 0.5 * h / depth_particles;
  return p * x * x * x / (3 * m.bending_modulus() * inertia) + p * x / (kappa * m.shear_modulus() * area);
}

// Axial modulus of a bar `rows` particles thick (plane strain: E / (1 - nu^2) expected), from
// the strain between x = L/4 and 3L/4 of a 120-particle bar pulled at its end.
double bar_modulus_error(int rows, const CorrectionRecipe& recipe) {
  const double l0 = 0.01, length = 120 * l0;
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  Body<double, 2> body(m, l0, 2.0, SurfaceCorrection::none);
  body.fill({{-2 * l0, 0, length, rows * l0}});
  body.rebuild_bonds();
  apply_surface_correction(recipe, body.stencil(), body.particles, body.bonds);
  const double force = 1e5;
  std::vector<std::size_t> end;
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (body.x0(p) < 0) body.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
    if (body.x0(p) > length - l0) end.push_back(p);
  }
  for (std::size_t p : end) body.particles.load_x[p] = force / double(end.size());
  StaticSettings s;
  s.kinematics = Kinematics::small;
  solve_static(body, s);
  double a = 0, b = 0;
  int na = 0, nb = 0;
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (body.particles.i[p] == 30) a += body.particles.ux[p], ++na;
    if (body.particles.i[p] == 90) b += body.particles.ux[p], ++nb;
  }
  const double strain = (b / nb - a / na) / (60 * l0);
  const double modulus = force / (rows * l0 * strain);
  return 100 * (modulus / m.bending_modulus() - 1);
}

}  // namespace

int main(int argc, char** argv) {
  const double ld = argc > 1 ? std::stod(argv[1]) : 10.0;
  struct Candidate {
    const char* name;
    CorrectionRecipe recipe;
  };
  const std::vector<Candidate> candidates = {
      {"none", {false, PairMean::arithmetic}},
      {"pair-arith", {true, PairMean::arithmetic}},
      {"pair-harm", {true, PairMean::harmonic}},
      {"pair-geom", {true, PairMean::geometric}},
  };
  std::printf("axial modulus of thin bars vs E/(1-nu^2), plane strain (%%)\n%-16s", "rows");
  for (int rows : {1, 2, 3, 4, 6, 10}) std::printf("%8d", rows);
  std::printf("\n");
  for (const auto& c : candidates) {
    std::printf("%-16s", c.name);
    for (int rows : {1, 2, 3, 4, 6, 10}) std::printf("%8.2f", bar_modulus_error(rows, c.recipe));
    std::printf("\n");
  }
  for (PlaneModel plane : {PlaneModel::strain, PlaneModel::stress}) {
    std::printf("plane %s, L/H = %g, error of tip deflection vs Timoshenko (%%)\n",
                material_schema().word("plane", int(plane)).c_str(), ld);
    std::printf("%-16s", "depth");
    const std::vector<int> depths = {4, 5, 8, 10, 16, 20, 32};
    for (int d : depths) std::printf("%8d", d);
    std::printf("\n");
    for (const auto& c : candidates) {
      std::printf("%-16s", c.name);
      for (int d : depths)
        std::printf("%8.2f", 100 * (tip_deflection(d, c.recipe, plane, ld) / timoshenko(plane, ld, d) - 1));
      std::printf("\n");
    }
  }
}
