// A reference topology optimiser for the benchmarks, on either lattice's mesh: SIMP with the
// modified power law E(x) = Emin + x^p (E0 - Emin), a sensitivity filter of radius rmin (in
// elements), and the optimality-criteria update (Sigmund 2001; Andreassen et al. 2011, "Efficient
// topology optimization in MATLAB using 88 lines of code", and the 3D codes after it), solved by
// CHOLMOD. Written from the method's description. What differs between the dimensions is the
// element: a bilinear plane-stress square (2 x 2 Gauss points) or a trilinear brick (2 x 2 x 2).
//
// The mesh has nx x ny (x nz) unit elements, element (ex, ey[, ez]) with corners (ex, ey, ...) ..
// (ex + 1, ey + 1, ...); nodes (i, j[, k]), Dimension dofs each. Elements are numbered x fastest:
// e = ey nx + ex, or (ez ny + ey) nx + ex.
#pragma once

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace mpstopo::reference {

// The extents and the defaults of each dimension's benchmark: the 80 x 50 cantilever of the
// 88-line code, and a 48 x 24 x 24 one.
template <int Dimension>
struct SimpMesh;

template <>
struct SimpMesh<2> {
  int nx = 80, ny = 50;
  double volume_fraction = 0.5;
  double filter_radius = 3;
  int max_iterations = 300;
  std::array<int, 2> extent() const { return {nx, ny}; }
};

template <>
struct SimpMesh<3> {
  int nx = 48, ny = 24, nz = 24;
  double volume_fraction = 0.3;
  double filter_radius = 1.5;
  int max_iterations = 200;
  std::array<int, 3> extent() const { return {nx, ny, nz}; }
};

template <int Dimension>
struct SimpProblem : SimpMesh<Dimension> {
  using Node = std::array<int, Dimension>;
  double penalty = 3;
  double young_modulus = 1, void_modulus = 1e-9, poisson_ratio = 0.3;
  double change_tolerance = 0.01;   // stop when no density changes by more than this
  std::vector<Node> clamped_nodes;  // every dof fixed
  // Nodes with some dofs fixed: node, which components are.
  std::vector<std::pair<Node, std::array<bool, Dimension>>> fixed_nodes;
  std::vector<std::pair<Node, std::array<double, Dimension>>> point_loads;  // node, force
  // Elements kept solid (density 1, not designed: loaded cells, supports), [e]; empty: every
  // element is designed. The volume fraction is of all elements, passive ones included.
  std::vector<char> passive_solid;
};

struct SimpResult {
  std::vector<double> density;  // [e]
  double compliance = 0;        // of the grey design
  int iterations = 0;
};

template <int Dimension>
SimpResult solve_simp(const SimpProblem<Dimension>& problem);

// Compliance F.u of a 0/1 design (solid[e]) on the same mesh, void elements at void_modulus.
template <int Dimension>
double design_compliance(const SimpProblem<Dimension>& problem, const std::vector<bool>& solid);

// The solid elements joined to a clamped (or fixed) node through elements that share edges
// (faces): a 0/1 design without the pieces that would float (and make its stiffness singular but
// for the void modulus).
template <int Dimension>
std::vector<bool> attached_to_clamp(const SimpProblem<Dimension>& problem, const std::vector<bool>& solid);

// The solid elements of the densest `count` elements (ties broken by index): the rounding of a
// grey design to a 0/1 design at the same volume.
std::vector<bool> round_to_volume(const std::vector<double>& density, std::size_t count);

}  // namespace mpstopo::reference
