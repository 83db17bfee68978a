// Analyses a design under a scene's loads and supports: the cells of the design (the i, j
// columns of a particles CSV, e.g. final_particles.csv of `mpstopo optimize`, and k for a 3D
// scene) plus the scene's supports, solved by the particle engine (the scene's kinematics, or
// --kinematics) and, with --calculix, by CalculiX with one element per particle (8-node plane
// elements, or 20-node bricks C3D20R in 3D; NLGEOM for finite kinematics). Prints the probes'
// mean displacements and the external work F.u as JSON.
//
//   evaluate_design SCENE.toml DESIGN.csv [--kinematics small|finite] [--calculix] [--work DIR]
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_keys.h"
#include "engine/io/scene_setup.h"
#include "engine/model/conditions.h"
#include "engine/model/energy.h"
#include "engine/optimize/topology_change.h"
#include "engine/solve/static_solver.h"
#include "tools/calculix/calculix_model.h"

using namespace mpstopo;

namespace {

// The cells (i, j, k) of a particles CSV; k = 0 when its header has no k column.
std::set<std::array<int, 3>> read_cells(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  std::string line;
  std::getline(in, line);
  const bool solid = line.rfind("i,j,k,", 0) == 0;
  std::set<std::array<int, 3>> cells;
  while (std::getline(in, line)) {
    int i = 0, j = 0, k = 0;
    // A 2D row's third field is x0, of which %d reads the integer part: counted, not used.
    if (std::sscanf(line.c_str(), "%d,%d,%d", &i, &j, &k) >= (solid ? 3 : 2))
      cells.insert({i, j, solid ? k : 0});
  }
  return cells;
}

// What both lattices' analyses print first: the run, and the engine's external work.
template <class B>
nlohmann::json analysis(const Scene& scene, const std::string& design, const B& body, Kinematics kinematics,
                        const StaticResult& r) {
  nlohmann::json out;
  out["scene"] = scene.source;
  out["design"] = design;
  out["particles"] = body.size();
  out["kinematics"] = word_of(kinematics);
  out["converged"] = r.converged;
  out["work"] = load_work(body);
  return out;
}

// CalculiX's probe displacements: `fe` lists the cells of every probe, probe after probe; each
// probe's mean of the first `components` of theirs.
template <class Displacements>
void add_calculix_probes(nlohmann::json& out, const std::vector<ProbeSelection>& probes,
                         const Displacements& fe, std::size_t components) {
  std::size_t at = 0;
  for (const ProbeSelection& probe : probes) {
    std::vector<double> sum(components, 0.0);
    const std::size_t count = probe.particles.size();
    for (std::size_t q = 0; q < count; ++q, ++at)
      for (std::size_t a = 0; a < components; ++a) sum[a] += fe[at][a];
    for (double& v : sum) v /= double(count);
    out["calculix"]["probes"][probe.name] = sum;
  }
}

// The 3D counterpart of main's analysis: the design on the cubic lattice, and by C3D20R bricks.
int evaluate_3d(const Scene& scene, const std::set<std::array<int, 3>>& cells, const std::string& design,
                bool use_calculix, const std::filesystem::path& work) {
  Body<double, 3> body = build_body<double, 3>(scene);
  std::vector<bool> keep(body.size());
  const auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q)
    keep[q] = (p.flags[q] & ParticleFlags<3>::support) || cells.count({p.i[q], p.j[q], p.k[q]});
  change_topology(body, keep, {});
  const auto probes = select_probes(scene, body);
  // The scene's solver settings (its linear solver too: scenes/3d/case2_*.toml ask for GMRES).
  StaticSettings s = scene.solver.statics;
  s.kinematics = scene.solver.kinematics();
  const StaticResult r = solve_static(body, s);
  nlohmann::json out = analysis(scene, design, body, s.kinematics, r);
  for (const auto& probe : probes) out["probes"][probe.name] = mean_displacement(body, probe.particles);
  if (use_calculix) {
    calculix::SolidModel m;
    m.spacing = body.spacing();
    m.young_modulus = scene.material.young_modulus;
    m.poisson_ratio = scene.material.poisson_ratio;
    m.nonlinear_geometry = s.kinematics == Kinematics::finite;
    for (std::size_t q = 0; q < body.size(); ++q) {
      const calculix::SolidCell c{p.i[q], p.j[q], p.k[q]};
      m.cells.push_back(c);
      // A support that holds some of a particle's unknowns is held whole here (the scenes this
      // tool serves hold their supports whole).
      if (p.flags[q] & ParticleFlags<3>::support) m.fixed_cells.push_back(c);
      if (p.load_x[q] != 0 || p.load_y[q] != 0 || p.load_z[q] != 0)
        m.loads.push_back({c, {p.load_x[q], p.load_y[q], p.load_z[q]}});
    }
    for (const auto& probe : probes)
      for (std::size_t q : probe.particles) m.probes.push_back({p.i[q], p.j[q], p.k[q]});
    add_calculix_probes(out, probes, calculix::solve(m, work, "design"), 3);
  }
  std::cout << out.dump(2) << '\n';
  return r.converged ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(
        stderr,
        "usage: evaluate_design SCENE.toml DESIGN.csv [--kinematics small|finite] [--calculix] [--work DIR]\n");
    return 2;
  }
  try {
    Scene scene = load_scene(argv[1]);
    const auto cells = read_cells(argv[2]);
    bool use_calculix = false;
    std::filesystem::path work =
        std::filesystem::temp_directory_path() / ("mpstopo_evaluate_design_" + std::to_string(::getpid()));
    for (int k = 3; k < argc; ++k) {
      const std::string a = argv[k];
      if (a == "--calculix")
        use_calculix = true;
      else if (a == "--kinematics" && k + 1 < argc) {
        const std::string w = argv[++k];
        if (w != "small" && w != "finite") throw InputError("--kinematics takes small or finite, not " + w);
        scene.solver.set_kinematics(w == "small" ? Kinematics::small : Kinematics::finite);
      } else if (a == "--work" && k + 1 < argc)
        work = argv[++k];
      else
        throw InputError("unknown argument " + a);
    }
    if (scene.lattice.dimension == 3) return evaluate_3d(scene, cells, argv[2], use_calculix, work);
    Body<double, 2> body = build_body<double>(scene);
    std::vector<bool> keep(body.size());
    for (std::size_t p = 0; p < body.size(); ++p)
      keep[p] = (body.particles.flags[p] & (fixed_x | fixed_y | fixed_rotation)) ||
                cells.count({body.particles.i[p], body.particles.j[p], 0});
    change_topology(body, keep, {});
    const auto probes = select_probes(scene, body);
    StaticSettings s;
    s.kinematics = scene.solver.kinematics();
    s.tolerance = scene.solver.statics.tolerance;
    const StaticResult r = solve_static(body, s);
    nlohmann::json out = analysis(scene, argv[2], body, s.kinematics, r);
    for (const auto& probe : probes) {
      const auto d = probe_displacement(body, probe);
      out["probes"][probe.name] = {d[0], d[1]};
    }
    if (use_calculix) {
      calculix::Model m;
      m.spacing = body.spacing();
      m.thickness = scene.material.thickness;
      m.young_modulus = scene.material.young_modulus;
      m.poisson_ratio = scene.material.poisson_ratio;
      m.plane_stress = scene.material.plane == PlaneModel::stress;
      m.subdivisions = 1;
      m.nonlinear_geometry = s.kinematics == Kinematics::finite;
      for (std::size_t p = 0; p < body.size(); ++p) {
        const calculix::Cell c{body.particles.i[p], body.particles.j[p]};
        m.cells.push_back(c);
        if (body.particles.flags[p] & (fixed_x | fixed_y)) m.fixed_cells.push_back(c);
        if (body.particles.load_x[p] != 0 || body.particles.load_y[p] != 0)
          m.loads.push_back({c, body.particles.load_x[p], body.particles.load_y[p]});
      }
      for (const auto& probe : probes)
        for (std::size_t q : probe.particles) m.probes.push_back({body.particles.i[q], body.particles.j[q]});
      const calculix::Result fe = calculix::solve(m, work, "design");
      add_calculix_probes(out, probes, fe.probe_displacement, 2);
      out["calculix"]["strain_energy"] = fe.strain_energy;
    }
    std::cout << out.dump(2) << '\n';
    return r.converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "evaluate_design: %s\n", e.what());
    return 2;
  }
}
