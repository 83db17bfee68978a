// The 3D counterpart of tools/reference/simp.h: SIMP with the modified power law
// E(x) = Emin + x^p (E0 - Emin), a sensitivity filter of radius rmin (in elements) and the
// optimality-criteria update, on a regular mesh of 8-node trilinear bricks (the method of Sigmund
// 2001 and of the 3D codes after it, written here from its description; the element stiffness
// from 2 x 2 x 2 Gauss integration), solved by CHOLMOD.
//
// The mesh has nx x ny x nz unit cube elements, element (ex, ey, ez) with corners (ex, ey, ez) ..
// (ex + 1, ey + 1, ez + 1); nodes (i, j, k), three dofs each. Element e = (ez ny + ey) nx + ex.
#pragma once

#include <array>
#include <vector>

namespace mpstopo::reference {

struct SimpProblem3 {
  int nx = 48, ny = 24, nz = 24;
  double volume_fraction = 0.3;
  double penalty = 3;
  double filter_radius = 1.5;
  double young_modulus = 1, void_modulus = 1e-9, poisson_ratio = 0.3;
  int max_iterations = 200;
  double change_tolerance = 0.01;
  std::vector<std::array<int, 3>> clamped_nodes;                                  // every dof fixed
  std::vector<std::pair<std::array<int, 3>, std::array<double, 3>>> point_loads;  // node, force
  std::vector<char> passive_solid;  // elements kept solid, [e]; empty: every element designed
};

struct SimpResult3 {
  std::vector<double> density;  // [e]
  double compliance = 0;        // of the grey design
  int iterations = 0;
};

SimpResult3 solve_simp(const SimpProblem3& problem);

// Compliance F.u of a 0/1 design on the same mesh, void elements at void_modulus.
double design_compliance(const SimpProblem3& problem, const std::vector<bool>& solid);

// The solid elements joined to a clamped node through elements that share faces.
std::vector<bool> attached_to_clamp(const SimpProblem3& problem, const std::vector<bool>& solid);

}  // namespace mpstopo::reference
