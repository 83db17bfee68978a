// A reference topology optimiser for the cantilever benchmark: SIMP with the modified
// power law E(x) = Emin + x^p (E0 - Emin), a sensitivity filter of radius rmin (in elements),
// and the optimality-criteria update, on a regular mesh of bilinear plane-stress elements
// (Sigmund 2001; Andreassen et al. 2011, "Efficient topology optimization in MATLAB using 88
// lines of code"). Written from the method's description; the element stiffness comes from
// 2 x 2 Gauss integration.
//
// The mesh has nx x ny unit square elements, element (ex, ey) with corners (ex, ey) ..
// (ex + 1, ey + 1); nodes (i, j), 0 <= i <= nx, 0 <= j <= ny, two dofs each.
#pragma once

#include <array>
#include <vector>

namespace mpstopo::reference {

struct SimpProblem {
  int nx = 80, ny = 50;
  double volume_fraction = 0.5;
  double penalty = 3;
  double filter_radius = 3;
  double young_modulus = 1, void_modulus = 1e-9, poisson_ratio = 0.3;
  int max_iterations = 300;
  double change_tolerance = 0.01;                 // stop when no density changes by more than this
  std::vector<std::array<int, 2>> clamped_nodes;  // both dofs fixed
  // Nodes with some dofs fixed: node, {x fixed, y fixed}.
  std::vector<std::pair<std::array<int, 2>, std::array<bool, 2>>> fixed_nodes;
  std::vector<std::pair<std::array<int, 2>, std::array<double, 2>>> point_loads;  // node, force
  // Elements kept solid (density 1, not designed: loaded cells, supports), [ey * nx + ex]; empty:
  // every element is designed. The volume fraction is of all elements, passive ones included.
  std::vector<char> passive_solid;
};

struct SimpResult {
  std::vector<double> density;  // [ey * nx + ex]
  double compliance = 0;        // of the grey design
  int iterations = 0;
};

SimpResult solve_simp(const SimpProblem& problem);

// Compliance F.u of a 0/1 design (solid[e]) on the same mesh, void elements at void_modulus.
double design_compliance(const SimpProblem& problem, const std::vector<bool>& solid);

// The solid elements joined to a clamped (or fixed) node through elements that share edges: a 0/1
// design without the pieces that would float (and make its stiffness singular but for the void
// modulus).
std::vector<bool> attached_to_clamp(const SimpProblem& problem, const std::vector<bool>& solid);

// The solid elements of the densest `count` elements (ties broken by index): the rounding of a
// grey design to a 0/1 design at the same volume.
std::vector<bool> round_to_volume(const std::vector<double>& density, std::size_t count);

}  // namespace mpstopo::reference
