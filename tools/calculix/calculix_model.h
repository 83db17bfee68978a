// An independent finite-element reference: a set of lattice cells meshed with plane elements
// and solved by CalculiX (Debian package calculix-ccx, program `ccx`).
//
// Each cell (i, j) of side l0 becomes s x s elements (8-node quadrilaterals, or 4-node with
// `linear_elements`), sharing nodes with its neighbours. A particle's load becomes a uniform
// body force over its cell, so its resultant acts at the particle, as in the particle model.
// Results: the displacement at cell centres (a node when s is even; otherwise the mean of the
// cell's four corners) and the total strain energy.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace mpstopo::calculix {

struct Cell {
  int i = 0, j = 0;
};

struct CellLoad {
  Cell cell;
  double fx = 0, fy = 0;  // N on the whole cell
};

struct Model {
  double spacing = 0;  // l0
  double thickness = 1;
  double young_modulus = 0, poisson_ratio = 0;
  bool plane_stress = false;
  int subdivisions = 2;             // s elements per cell side
  bool linear_elements = false;     // CPE4/CPS4 instead of CPE8/CPS8
  bool nonlinear_geometry = false;  // *STATIC with NLGEOM
  std::vector<Cell> cells;
  std::vector<Cell> fixed_cells;  // every node of these cells is fixed in x and y
  // Every node of these cells fixed in x, y or both: cell, {fix x, fix y}.
  std::vector<std::pair<Cell, std::array<bool, 2>>> partly_fixed_cells;
  std::vector<CellLoad> loads;
  std::vector<Cell> probes;  // cells whose centre displacement is reported
  // Point loads on the lattice nodes (cell corners), N: (corner i, corner j) -> force.
  std::map<std::pair<int, int>, std::array<double, 2>> corner_loads;
  // Corner nodes fixed in x and/or y: (corner i, corner j) -> {fix x, fix y}; corners that no
  // cell touches are skipped.
  std::map<std::pair<int, int>, std::array<bool, 2>> fixed_corners;
};

struct Result {
  std::vector<std::array<double, 2>> probe_displacement;                     // in the order of Model::probes
  std::map<std::pair<int, int>, std::array<double, 2>> corner_displacement;  // of loaded corners
  double strain_energy = 0;                                                  // J
};

// The same for cubic cells (i, j, k) of side l0, each one 20-node brick with reduced integration
// (C3D20R), for the 3D particle model: a particle's load a uniform body force over its cell, the
// fixed cells' nodes held in x, y and z, a probe cell's displacement the mean of its 8 corners
// (under NLGEOM, of the last increment).
struct SolidCell {
  int i = 0, j = 0, k = 0;
};

struct SolidCellLoad {
  SolidCell cell;
  std::array<double, 3> force{0, 0, 0};  // N on the whole cell
};

struct SolidModel {
  double spacing = 0;
  double young_modulus = 0, poisson_ratio = 0;
  bool nonlinear_geometry = false;  // *STATIC with NLGEOM, as Model's
  std::vector<SolidCell> cells, fixed_cells, probes;
  std::vector<SolidCellLoad> loads;
};

// The displacements of Model::probes, in order.
std::vector<std::array<double, 3>> solve(const SolidModel& model, const std::filesystem::path& work_dir,
                                         const std::string& name);

// True when `ccx` is on the PATH.
bool available();

// Writes `work_dir/name.inp`, runs ccx there and reads the results. Throws std::runtime_error
// with ccx's output when it fails.
Result solve(const Model& model, const std::filesystem::path& work_dir, const std::string& name);

}  // namespace mpstopo::calculix
