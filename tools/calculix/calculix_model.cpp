#include "tools/calculix/calculix_model.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mpstopo::calculix {
namespace {

using Key = std::pair<long, long>;

// CalculiX expands plane-stress elements into a 3D layer of the section's thickness, which is
// plane stress only when thin: the layer is made this thin and the loads scaled to match.
constexpr double plane_stress_layer = 1e-3;

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A number as ccx prints it: Fortran's E format drops the E of a three-digit exponent
// ("6.018934-100" is 6.018934e-100), which sscanf would read as 6.018934.
double fortran_number(const std::string& token) {
  const std::size_t sign = token.find_last_of("+-");
  if (sign == std::string::npos || sign == 0 || token.find_first_of("eEdD") != std::string::npos)
    return std::strtod(token.c_str(), nullptr);
  const std::string with_e = token.substr(0, sign) + 'E' + token.substr(sign);
  return std::strtod(with_e.c_str(), nullptr);
}

// The last block of "node value value value" lines after a header containing `marker`.
std::map<int, std::array<double, 3>> last_block(const std::string& dat, const std::string& marker) {
  std::map<int, std::array<double, 3>> out;
  std::istringstream in(dat);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.find(marker) != std::string::npos) {
      out.clear();
      inside = true;
      continue;
    }
    if (!inside) continue;
    std::istringstream fields(line);
    int id = 0;
    std::string token;
    std::array<double, 3> v{0, 0, 0};
    int got = 0;
    if (fields >> id)
      for (got = 1; got < 4 && fields >> token; ++got) v[std::size_t(got - 1)] = fortran_number(token);
    if (got >= 2) {
      out[id] = v;
    } else if (!line.empty() && line.find_first_not_of(" \t\r") != std::string::npos) {
      inside = false;
    }
  }
  return out;
}

// The step of a static analysis; under NLGEOM in increments from a quarter of the load, as large
// as CalculiX's own control lets them grow. The material is St. Venant-Kirchhoff (linear elastic
// under NLGEOM), whose equilibrium does not depend on the load path: at most 10 % increments
// gave the 3D Case 2 deflections to 1e-8 relative with 2.7 times the factorisations.
void static_step(std::ostream& inp, bool nonlinear_geometry) {
  inp << "*STEP" << (nonlinear_geometry ? ", NLGEOM, INC=1000" : "") << "\n*STATIC\n";
  if (nonlinear_geometry) inp << "0.25, 1.0, 1e-6, 1.0\n";
}

}  // namespace

bool available() { return std::system("command -v ccx > /dev/null 2>&1") == 0; }

Result solve(const Model& m, const std::filesystem::path& dir, const std::string& name) {
  std::filesystem::create_directories(dir);
  const int s = m.subdivisions;
  const int q = m.linear_elements ? 1 : 2;  // node grid steps per element side
  const long cell_nodes = long(s) * q;      // node grid steps per cell side
  const double step = m.spacing / double(cell_nodes);
  const double layer = m.plane_stress ? plane_stress_layer * m.spacing : m.thickness;
  const double load_scale = layer / m.thickness;

  std::map<Key, int> node;
  std::ostringstream nodes, elements;
  // CalculiX reads numbers in fields of at most 20 characters: 12 digits fit.
  nodes.precision(12);
  const auto node_at = [&](long I, long J) {
    auto [it, fresh] = node.try_emplace({I, J}, int(node.size()) + 1);
    if (fresh) nodes << it->second << ", " << I * step << ", " << J * step << ", 0\n";
    return it->second;
  };
  std::map<std::pair<int, int>, std::vector<int>> cell_elements;
  int element = 0;
  for (const Cell& c : m.cells)
    for (int b = 0; b < s; ++b)
      for (int a = 0; a < s; ++a) {
        const long I = (long(c.i) * s + a) * q, J = (long(c.j) * s + b) * q;
        std::vector<int> n = {node_at(I, J), node_at(I + q, J), node_at(I + q, J + q), node_at(I, J + q)};
        if (q == 2) {
          n.push_back(node_at(I + 1, J));
          n.push_back(node_at(I + 2, J + 1));
          n.push_back(node_at(I + 1, J + 2));
          n.push_back(node_at(I, J + 1));
        }
        elements << ++element;
        for (int id : n) elements << ", " << id;
        elements << '\n';
        cell_elements[{c.i, c.j}].push_back(element);
      }
  const auto corner = [&](int ci, int cj) {
    auto it = node.find({long(ci) * cell_nodes, long(cj) * cell_nodes});
    if (it == node.end()) throw std::runtime_error("calculix: a loaded or fixed corner is not on the mesh");
    return it->second;
  };
  std::set<int> fixed, fixed_x, fixed_y;
  const auto fix_cell = [&](const Cell& c, std::set<int>& set) {
    for (long J = long(c.j) * cell_nodes; J <= long(c.j + 1) * cell_nodes; ++J)
      for (long I = long(c.i) * cell_nodes; I <= long(c.i + 1) * cell_nodes; ++I)
        if (auto it = node.find({I, J}); it != node.end()) set.insert(it->second);
  };
  for (const Cell& c : m.fixed_cells) fix_cell(c, fixed);
  for (const auto& [c, fix] : m.partly_fixed_cells) {
    if (fix[0]) fix_cell(c, fixed_x);
    if (fix[1]) fix_cell(c, fixed_y);
  }

  std::ostringstream inp;
  inp << "*NODE\n" << nodes.str();
  const char* type = m.plane_stress ? (q == 2 ? "CPS8" : "CPS4") : (q == 2 ? "CPE8" : "CPE4");
  inp << "*ELEMENT, TYPE=" << type << ", ELSET=EALL\n" << elements.str();
  inp << "*NSET, NSET=FIXED\n";
  for (int id : fixed) inp << id << '\n';
  std::vector<std::vector<int>> probe_corners;
  for (const Cell& c : m.probes) {
    // The centre is a node when the cell is split into an even number of elements.
    const auto centre =
        node.find({long(c.i) * cell_nodes + cell_nodes / 2, long(c.j) * cell_nodes + cell_nodes / 2});
    if (cell_nodes % 2 == 0 && centre != node.end()) {
      probe_corners.push_back({centre->second});
    } else {
      probe_corners.push_back(
          {corner(c.i, c.j), corner(c.i + 1, c.j), corner(c.i + 1, c.j + 1), corner(c.i, c.j + 1)});
    }
  }
  std::set<int> printed;
  for (const auto& list : probe_corners) printed.insert(list.begin(), list.end());
  for (const auto& [key, f] : m.corner_loads) printed.insert(corner(key.first, key.second));
  inp << "*NSET, NSET=OUT\n";
  for (int id : printed) inp << id << '\n';
  inp.precision(12);
  inp << "*MATERIAL, NAME=M\n*ELASTIC\n" << m.young_modulus << ", " << m.poisson_ratio << '\n';
  inp << "*SOLID SECTION, ELSET=EALL, MATERIAL=M\n" << layer << '\n';
  static_step(inp, m.nonlinear_geometry);
  inp << "*BOUNDARY\n";
  if (!fixed.empty()) inp << "FIXED, 1, 2, 0\n";
  for (int id : fixed_x) inp << id << ", 1, 1, 0\n";
  for (int id : fixed_y) inp << id << ", 2, 2, 0\n";
  for (const auto& [key, fix] : m.fixed_corners) {
    // A fixed corner where the design has no element is simply not there.
    const auto it = node.find({long(key.first) * cell_nodes, long(key.second) * cell_nodes});
    if (it == node.end()) continue;
    if (fix[0]) inp << it->second << ", 1, 1, 0\n";
    if (fix[1]) inp << it->second << ", 2, 2, 0\n";
  }
  if (!m.loads.empty()) {
    inp << "*DLOAD\n";
    // BX, BY: force per unit volume, so the cell's elements carry the particle's force.
    const double per_volume = load_scale / (m.spacing * m.spacing * layer);
    for (const CellLoad& l : m.loads)
      for (int e : cell_elements.at({l.cell.i, l.cell.j})) {
        if (l.fx != 0) inp << e << ", BX, " << l.fx * per_volume << '\n';
        if (l.fy != 0) inp << e << ", BY, " << l.fy * per_volume << '\n';
      }
  }
  if (!m.corner_loads.empty()) {
    inp << "*CLOAD\n";
    for (const auto& [key, f] : m.corner_loads) {
      if (f[0] != 0) inp << corner(key.first, key.second) << ", 1, " << f[0] * load_scale << '\n';
      if (f[1] != 0) inp << corner(key.first, key.second) << ", 2, " << f[1] * load_scale << '\n';
    }
  }
  inp << "*NODE PRINT, NSET=OUT\nU\n*EL PRINT, ELSET=EALL\nELSE\n*END STEP\n";
  {
    std::ofstream out(dir / (name + ".inp"));
    out << inp.str();
    if (!out) throw std::runtime_error("calculix: cannot write " + (dir / (name + ".inp")).string());
  }
  std::filesystem::remove(dir / (name + ".dat"));
  const std::string command = "cd '" + dir.string() + "' && ccx -i " + name + " > " + name + ".log 2>&1";
  if (std::system(command.c_str()) != 0 || !std::filesystem::exists(dir / (name + ".dat")))
    throw std::runtime_error("calculix: ccx failed:\n" + read_file(dir / (name + ".log")));
  const std::string dat = read_file(dir / (name + ".dat"));
  const auto u = last_block(dat, "displacements");
  const auto energy = last_block(dat, "energy");
  Result r;
  for (const auto& list : probe_corners) {
    std::array<double, 2> mean{0, 0};
    for (int id : list) {
      const auto& v = u.at(id);
      mean[0] += v[0] / double(list.size());
      mean[1] += v[1] / double(list.size());
    }
    r.probe_displacement.push_back(mean);
  }
  for (const auto& [key, f] : m.corner_loads) {
    const auto& v = u.at(corner(key.first, key.second));
    r.corner_displacement[key] = {v[0], v[1]};
  }
  for (const auto& [e, v] : energy) r.strain_energy += v[0];
  r.strain_energy /= load_scale;  // back to the model's thickness
  return r;
}

namespace {

// The C3D20R node of a brick at (I, J, K) on the grid of half cells: corners have even
// coordinates, mid-edge nodes exactly one odd one. Abaqus' and CalculiX's order: the corners of the
// face k, then of the face k + 1, then the mid-edges of those faces, then the vertical ones.
constexpr int brick_node[20][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 2},
                                   {2, 0, 2}, {2, 2, 2}, {0, 2, 2}, {1, 0, 0}, {2, 1, 0},
                                   {1, 2, 0}, {0, 1, 0}, {1, 0, 2}, {2, 1, 2}, {1, 2, 2},
                                   {0, 1, 2}, {0, 0, 1}, {2, 0, 1}, {2, 2, 1}, {0, 2, 1}};

}  // namespace

std::vector<std::array<double, 3>> solve(const SolidModel& m, const std::filesystem::path& dir,
                                         const std::string& name) {
  std::filesystem::create_directories(dir);
  std::map<std::array<long, 3>, int> node;
  std::ostringstream nodes, elements;
  const double half = 0.5 * m.spacing;
  const auto node_at = [&](long I, long J, long K) {
    const auto [it, fresh] = node.insert({{I, J, K}, int(node.size()) + 1});
    if (fresh) nodes << it->second << ", " << I * half << ", " << J * half << ", " << K * half << '\n';
    return it->second;
  };
  int element = 0;
  for (const SolidCell& c : m.cells) {
    elements << ++element;
    for (int n = 0; n < 20; ++n)
      elements << (n == 15 ? ",\n" : ", ")
               << node_at(2L * c.i + brick_node[n][0], 2L * c.j + brick_node[n][1],
                          2L * c.k + brick_node[n][2]);
    elements << '\n';
  }
  std::map<std::array<int, 3>, int> element_of;
  for (std::size_t e = 0; e < m.cells.size(); ++e)
    element_of[{m.cells[e].i, m.cells[e].j, m.cells[e].k}] = int(e) + 1;
  std::ostringstream inp;
  inp << "*NODE\n" << nodes.str() << "*ELEMENT, TYPE=C3D20R, ELSET=EALL\n" << elements.str();
  std::set<int> fixed;
  for (const SolidCell& c : m.fixed_cells)
    for (int n = 0; n < 20; ++n)
      fixed.insert(
          node.at({2L * c.i + brick_node[n][0], 2L * c.j + brick_node[n][1], 2L * c.k + brick_node[n][2]}));
  std::vector<std::vector<int>> probe_corners;
  std::set<int> out;
  for (const SolidCell& c : m.probes) {
    probe_corners.emplace_back();
    for (int n = 0; n < 8; ++n) {
      const int id =
          node.at({2L * c.i + brick_node[n][0], 2L * c.j + brick_node[n][1], 2L * c.k + brick_node[n][2]});
      probe_corners.back().push_back(id);
      out.insert(id);
    }
  }
  inp << "*NSET, NSET=FIXED\n";
  for (const int id : fixed) inp << id << '\n';
  inp << "*NSET, NSET=OUT\n";
  for (const int id : out) inp << id << '\n';
  inp << "*MATERIAL, NAME=M\n*ELASTIC\n" << m.young_modulus << ", " << m.poisson_ratio << '\n';
  inp << "*SOLID SECTION, ELSET=EALL, MATERIAL=M\n";
  static_step(inp, m.nonlinear_geometry);
  inp << "*BOUNDARY\nFIXED, 1, 3\n";
  const double per_volume = 1 / (m.spacing * m.spacing * m.spacing);
  if (!m.loads.empty()) inp << "*DLOAD\n";
  for (const SolidCellLoad& l : m.loads) {
    const int e = element_of.at({l.cell.i, l.cell.j, l.cell.k});
    const char* label[3] = {"BX", "BY", "BZ"};
    for (int a = 0; a < 3; ++a)
      if (l.force[std::size_t(a)] != 0)
        inp << e << ", " << label[a] << ", " << l.force[std::size_t(a)] * per_volume << '\n';
  }
  inp << "*NODE PRINT, NSET=OUT\nU\n*END STEP\n";
  {
    std::ofstream file(dir / (name + ".inp"));
    file << inp.str();
    if (!file) throw std::runtime_error("calculix: cannot write " + (dir / (name + ".inp")).string());
  }
  std::filesystem::remove(dir / (name + ".dat"));
  const std::string command = "cd '" + dir.string() + "' && ccx -i " + name + " > " + name + ".log 2>&1";
  if (std::system(command.c_str()) != 0 || !std::filesystem::exists(dir / (name + ".dat")))
    throw std::runtime_error("calculix: ccx failed:\n" + read_file(dir / (name + ".log")));
  const auto u = last_block(read_file(dir / (name + ".dat")), "displacements");
  std::vector<std::array<double, 3>> result;
  for (const auto& corners : probe_corners) {
    std::array<double, 3> mean{0, 0, 0};
    for (const int id : corners)
      for (int a = 0; a < 3; ++a) mean[std::size_t(a)] += u.at(id)[std::size_t(a)] / double(corners.size());
    result.push_back(mean);
  }
  return result;
}

}  // namespace mpstopo::calculix
