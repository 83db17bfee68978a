// Does a design converge as the lattice is refined? A scene optimised at its spacing divided by
// each refinement, by `mpstopo optimize` itself (run_optimization), with one filter radius; each
// final design measured: its holes, the thickness of its members (tools/design_metrics.h), the
// cells that differ from the coarsest design once averaged onto its lattice, and its compliance
// as independent finite elements find it (CalculiX, CPS4/CPE4, every design meshed at the
// finest spacing), normalised by the volume. With --simp, the SIMP reference
// (tools/reference/simp.h) on the same lattice with the same filter radius, its grey design
// rounded to 0/1 at the same volume, evaluated the same way.
//
//   length_scale_study SCENE.toml [--refinements 1,2,4,8] [--filter-radius R] [--out DIR]
//                      [--calculix] [--simp] [--reuse] [--thin T] [--json FILE] [--picture FILE]
//
// --reuse takes the designs of an earlier run in DIR instead of optimising again; --thin T
// reports the material in members thinner than T (default the filter radius). Writes
// DIR/refinement_K/ (the run's folder), DIR/simp_K/final_particles.csv, and the table on stdout.
#include <tbb/global_control.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/design_panels.h"
#include "engine/io/finished_design.h"
#include "engine/io/optimization_run.h"
#include "engine/io/results_io.h"
#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/topology_change.h"
#include "tools/calculix/calculix_model.h"
#include "tools/design_metrics.h"
#include "tools/reference/simp.h"

using namespace mpstopo;

namespace {

struct Options {
  std::string scene;
  std::vector<int> refinements{1, 2, 4, 8};
  double filter_radius = -1;  // the scene's
  std::filesystem::path out = "length_scale_study";
  bool calculix = false, simp = false, reuse = false;
  double thin = -1;
  std::string json, picture;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    const auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw InputError(a + ": expected a value");
      return argv[++k];
    };
    if (a == "--refinements") {
      o.refinements.clear();
      std::stringstream list(value());
      for (std::string item; std::getline(list, item, ',');) o.refinements.push_back(std::stoi(item));
    } else if (a == "--filter-radius") {
      o.filter_radius = std::stod(value());
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--calculix") {
      o.calculix = true;
    } else if (a == "--simp") {
      o.simp = true;
    } else if (a == "--reuse") {
      o.reuse = true;
    } else if (a == "--thin") {
      o.thin = std::stod(value());
    } else if (a == "--json") {
      o.json = value();
    } else if (a == "--picture") {
      o.picture = value();
    } else if (o.scene.empty() && a.rfind("--", 0) != 0) {
      o.scene = a;
    } else {
      throw InputError("unknown argument " + a);
    }
  }
  if (o.scene.empty()) throw InputError("no scene given");
  return o;
}

Scene refined_scene(const Options& o, int refinement) {
  Scene s = load_scene(o.scene);
  s.lattice.spacing /= refinement;
  if (!s.optimize) throw InputError(o.scene + ": [optimize]: the study needs an optimisation scene");
  if (o.filter_radius >= 0) s.optimize->rule.filter_radius = o.filter_radius;
  return s;
}

DesignCells cells_of(const Body<double, 2>& body) {
  DesignCells c;
  c.i.assign(body.particles.i.begin(), body.particles.i.end());
  c.j.assign(body.particles.j.begin(), body.particles.j.end());
  c.spacing = body.spacing();
  return c;
}

// The full body of the scene reduced to `cells` (supports always kept): the design with the
// scene's supports and loads.
Body<double, 2> design_body(const Scene& scene, const DesignCells& cells) {
  Body<double, 2> body = build_body<double>(scene);
  std::vector<std::pair<int, int>> sorted;
  for (std::size_t k = 0; k < cells.i.size(); ++k) sorted.push_back({cells.i[k], cells.j[k]});
  std::sort(sorted.begin(), sorted.end());
  std::vector<bool> keep(body.size());
  // Supports, loads and frozen cells are in every design of the scene (a smoothed outline can cut
  // a loaded corner: the load would lose a share).
  const DesignDomain domain(body, scene.optimize->frozen);
  for (std::size_t q = 0; q < body.size(); ++q)
    keep[q] =
        domain.role(body.particles.i[q], body.particles.j[q]) != CellRole::design ||
        std::binary_search(sorted.begin(), sorted.end(), std::pair{body.particles.i[q], body.particles.j[q]});
  change_topology(body, keep, {});
  return body;
}

// Compliance F.u = 2 U of a design body by CalculiX, every cell split `subdivisions` times a side.
double calculix_compliance(const Scene& scene, const Body<double, 2>& body, int subdivisions,
                           const std::filesystem::path& dir, const std::string& name) {
  calculix::Model m;
  m.spacing = body.spacing();
  m.thickness = scene.material.thickness;
  m.young_modulus = scene.material.young_modulus;
  m.poisson_ratio = scene.material.poisson_ratio;
  m.plane_stress = scene.material.plane == PlaneModel::stress;
  m.subdivisions = subdivisions;
  m.linear_elements = true;
  const auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const calculix::Cell c{p.i[q], p.j[q]};
    m.cells.push_back(c);
    if (p.flags[q] & (fixed_x | fixed_y))
      m.partly_fixed_cells.push_back({c, {bool(p.flags[q] & fixed_x), bool(p.flags[q] & fixed_y)}});
    if (p.load_x[q] != 0 || p.load_y[q] != 0) m.loads.push_back({c, p.load_x[q], p.load_y[q]});
  }
  return 2 * calculix::solve(m, dir, name).strain_energy;
}

// The SIMP reference on the scene's lattice: one element a cell of the domain's bounding box,
// supports and loaded (and frozen) cells solid and not designed, the supports' nodes fixed as
// the particles are, each load shared by its cell's four corners. The volume is the target's
// share of the structural cells plus the supports.
struct SimpSetup {
  reference::SimpProblem<2> problem;
  int i0 = 0, j0 = 0;
  std::size_t solid_count = 0;  // elements of the 0/1 design
};

SimpSetup simp_setup(const Scene& scene, const Body<double, 2>& full, const DesignDomain& domain) {
  SimpSetup s;
  reference::SimpProblem<2>& pr = s.problem;
  s.i0 = domain.imin(), s.j0 = domain.jmin();
  pr.nx = domain.imax() - domain.imin() + 1;
  pr.ny = domain.jmax() - domain.jmin() + 1;
  if (full.size() != std::size_t(pr.nx) * std::size_t(pr.ny))
    throw InputError(scene.source + ": --simp needs a rectangular domain");
  pr.young_modulus = scene.material.young_modulus;
  pr.poisson_ratio = scene.material.poisson_ratio;
  if (scene.material.plane != PlaneModel::stress)
    throw InputError(scene.source + ": --simp needs plane stress");
  const double l0 = full.spacing();
  pr.filter_radius = requested_filter_radius(scene.optimize->rule, domain, l0) / l0;
  pr.passive_solid.assign(full.size(), 0);
  std::size_t supports = 0;
  const auto& p = full.particles;
  const double force_scale = 1.0 / scene.material.thickness;  // the elements are of unit thickness
  for (std::size_t q = 0; q < full.size(); ++q) {
    const int ex = p.i[q] - s.i0, ey = p.j[q] - s.j0;
    const std::size_t e = std::size_t(ey) * std::size_t(pr.nx) + std::size_t(ex);
    const bool support = p.flags[q] & (fixed_x | fixed_y | fixed_rotation);
    if (support || domain.role(p.i[q], p.j[q]) != CellRole::design) pr.passive_solid[e] = 1;
    supports += support;
    if (p.flags[q] & (fixed_x | fixed_y))
      for (const auto& corner : {std::array<int, 2>{ex, ey}, {ex + 1, ey}, {ex, ey + 1}, {ex + 1, ey + 1}})
        pr.fixed_nodes.push_back({corner, {bool(p.flags[q] & fixed_x), bool(p.flags[q] & fixed_y)}});
    if (p.load_x[q] != 0 || p.load_y[q] != 0)
      for (const auto& corner : {std::array<int, 2>{ex, ey}, {ex + 1, ey}, {ex, ey + 1}, {ex + 1, ey + 1}})
        pr.point_loads.push_back(
            {corner, {0.25 * force_scale * p.load_x[q], 0.25 * force_scale * p.load_y[q]}});
  }
  const double target = scene.optimize->rule.target_mass_ratio;
  const std::size_t structural = domain.structural_cells();
  s.solid_count = std::size_t(std::llround(target * double(structural))) + supports;
  pr.volume_fraction = double(s.solid_count) / double(full.size());
  pr.max_iterations = 300;
  return s;
}

struct Row {
  int refinement = 0;
  double spacing = 0;
  std::size_t cells = 0;
  int stages = 0, iterations = 0;
  double seconds = 0, mass_ratio = 0;
  std::size_t holes = 0;
  double thin = 0, thickness_p01 = 0, thickness_p05 = 0, differing = 0;
  double compliance = 0, normalised = 0;  // CalculiX; x mass ratio / target
  double smoothed = 0;  // of the smoothed outline on the finest lattice, x mass ratio / target
  std::string stop;
};

void print(const std::vector<Row>& rows, const std::string& what, double thin) {
  std::printf("\n%s\n", what.c_str());
  std::printf("%10s %9s %8s %7s %9s %8s %6s %8s %8s %8s %9s %11s %11s %11s\n", "refinement", "spacing",
              "cells", "stages", "seconds", "mass", "holes", "thin<", "t_1%", "t_5%", "differ", "compliance",
              "C x MR/MR*", "smoothed");
  for (const Row& r : rows)
    std::printf("%10d %9.5g %8zu %7d %9.2f %8.4f %6zu %7.2f%% %8.3g %8.3g %8.2f%% %11.5g %11.5g %11.5g\n",
                r.refinement, r.spacing, r.cells, r.stages ? r.stages : r.iterations, r.seconds, r.mass_ratio,
                r.holes, 100 * r.thin, r.thickness_p01, r.thickness_p05, 100 * r.differing, r.compliance,
                r.normalised, r.smoothed);
  std::printf(
      "(thin<: material in members thinner than %g; t_1%%, t_5%%: the member thickness below which 1 %% "
      "and 5 %% of the material lies; differ: cells that differ from the coarsest design on its lattice)\n",
      thin);
}

nlohmann::json to_json(const std::vector<Row>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const Row& r : rows)
    a.push_back({{"refinement", r.refinement},
                 {"spacing", r.spacing},
                 {"cells", r.cells},
                 {"stages", r.stages},
                 {"iterations", r.iterations},
                 {"seconds", r.seconds},
                 {"mass_ratio", r.mass_ratio},
                 {"holes", r.holes},
                 {"thin_fraction", r.thin},
                 {"thickness_1_percent", r.thickness_p01},
                 {"thickness_5_percent", r.thickness_p05},
                 {"differing_fraction", r.differing},
                 {"compliance_calculix", r.compliance},
                 {"volume_normalised_compliance", r.normalised},
                 {"smoothed_volume_normalised_compliance", r.smoothed},
                 {"stop_reason", r.stop}});
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    std::filesystem::create_directories(o.out);
    const int finest = *std::max_element(o.refinements.begin(), o.refinements.end());
    const int coarsest = *std::min_element(o.refinements.begin(), o.refinements.end());
    const Scene base = refined_scene(o, 1);
    const Body<double, 2> base_full = build_body<double>(base);
    const double radius = requested_filter_radius(
        base.optimize->rule, DesignDomain(base_full, base.optimize->frozen), base.lattice.spacing);
    const Scene finest_scene = refined_scene(o, finest);
    const Body<double, 2> finest_full = build_body<double>(finest_scene);
    const DesignDomain finest_domain(finest_full, finest_scene.optimize->frozen);
    const double thin = o.thin > 0 ? o.thin : radius;
    const double target = base.optimize->rule.target_mass_ratio;
    // The box every grid covers: the domain's bounding box at the coarsest spacing.
    double x0 = 0, y0 = 0, w = 0, h = 0;
    metrics::CellGrid coarse_grid, coarse_simp_grid;
    std::vector<Row> rows, simp_rows;
    std::vector<DesignPanel> panels, simp_panels;
    for (const int k : o.refinements) {
      const Scene s = refined_scene(o, k);
      const std::filesystem::path dir = o.out / ("refinement_" + std::to_string(k));
      Row row;
      row.refinement = k;
      row.spacing = s.lattice.spacing;
      const Body<double, 2> full = build_body<double>(s);
      const DesignDomain domain(full, s.optimize->frozen);
      if (k == coarsest) {
        x0 = domain.imin() * s.lattice.spacing, y0 = domain.jmin() * s.lattice.spacing;
        w = (domain.imax() - domain.imin() + 1) * s.lattice.spacing;
        h = (domain.jmax() - domain.jmin() + 1) * s.lattice.spacing;
      }
      if (!(o.reuse && std::filesystem::exists(dir / "summary.json"))) {
        OptimizationOptions run;
        run.picture_every = 0;
        run.verbosity = Verbosity::quiet;
        const auto start = std::chrono::steady_clock::now();
        run_optimization(s, dir, run, &std::cerr);
        std::fprintf(stderr, "refinement %d: %.1f s\n", k,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      }
      const nlohmann::json summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
      row.stages = summary.at("stages").get<int>();
      row.seconds = summary.at("wall_seconds").get<double>();
      row.mass_ratio = summary.at("mass_ratio").get<double>();
      row.stop = summary.at("stop_reason").get<std::string>();
      const DesignCells design = read_finished_design(dir).cells;
      const auto measure = [&](Row& r, const DesignCells& cells, metrics::CellGrid& coarse_of,
                               const std::string& name) {
        r.cells = cells.i.size();
        r.holes = metrics::holes(cells);
        const metrics::CellGrid grid = metrics::grid_of(cells, x0, y0, w, h);
        // The members' thickness in the design domain: the supports' cells (a clamp's columns,
        // say) are material around it but no member of the design.
        std::vector<char> in_design(grid.solid.size(), 0);
        for (int b = 0; b < grid.height; ++b)
          for (int a = 0; a < grid.width; ++a)
            in_design[std::size_t(b) * std::size_t(grid.width) + std::size_t(a)] =
                domain.role(grid.i0 + a, grid.j0 + b) != CellRole::support;
        const std::vector<double> t = metrics::local_thickness(grid, 2, &in_design);
        r.thin = metrics::fraction_below(t, thin);
        r.thickness_p01 = metrics::quantile(t, 0.01);
        r.thickness_p05 = metrics::quantile(t, 0.05);
        if (k == coarsest) coarse_of = grid;
        r.differing = metrics::differing_fraction(coarse_of, grid, k / coarsest);
        if (o.calculix) {
          r.compliance = calculix_compliance(s, design_body(s, cells), finest / k, o.out / "calculix", name);
          r.normalised = r.compliance * r.mass_ratio / target;
          const Body<double, 2> smooth =
              design_body(finest_scene, metrics::smoothed_on_finer_lattice(cells, finest / k));
          std::size_t structural = 0;
          for (std::size_t q = 0; q < smooth.size(); ++q)
            structural +=
                finest_domain.role(smooth.particles.i[q], smooth.particles.j[q]) != CellRole::support;
          r.smoothed = calculix_compliance(finest_scene, smooth, 1, o.out / "calculix", name + "_smooth") *
                       double(structural) / double(finest_domain.structural_cells()) / target;
        }
      };
      measure(row, design, coarse_grid, "design_" + std::to_string(k));
      rows.push_back(row);
      panels.push_back({"l0 = " + std::to_string(s.lattice.spacing).substr(0, 6) + ": " +
                            std::to_string(design.i.size()) + " cells, " + std::to_string(row.holes) +
                            " holes",
                        design, cells_of(full)});
      if (o.simp) {
        const std::filesystem::path simp_dir = o.out / ("simp_" + std::to_string(k));
        std::filesystem::create_directories(simp_dir);
        Row sr = row;
        sr.stages = 0;
        const SimpSetup setup = simp_setup(s, full, domain);
        if (!(o.reuse && std::filesystem::exists(simp_dir / "final_particles.csv"))) {
          const auto start = std::chrono::steady_clock::now();
          reference::SimpResult simp = reference::solve_simp(setup.problem);
          const double seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          for (std::size_t e = 0; e < simp.density.size(); ++e)
            if (setup.problem.passive_solid[e]) simp.density[e] = 2;  // rounded solid first
          const std::vector<bool> solid = reference::attached_to_clamp(
              setup.problem, reference::round_to_volume(simp.density, setup.solid_count));
          std::ofstream csv(simp_dir / "final_particles.csv");
          csv << "i,j\n";
          for (std::size_t e = 0; e < solid.size(); ++e)
            if (solid[e])
              csv << setup.i0 + int(e % std::size_t(setup.problem.nx)) << ','
                  << setup.j0 + int(e / std::size_t(setup.problem.nx)) << '\n';
          std::ofstream(simp_dir / "simp.json") << nlohmann::json{
              {"iterations", simp.iterations},
              {"seconds", seconds},
              {"grey_compliance", simp.compliance}}.dump(2);
        }
        const nlohmann::json info = nlohmann::json::parse(std::ifstream(simp_dir / "simp.json"));
        sr.iterations = info.at("iterations").get<int>();
        sr.seconds = info.at("seconds").get<double>();
        DesignCells simp_design;
        simp_design.spacing = s.lattice.spacing;
        {
          std::ifstream in(simp_dir / "final_particles.csv");
          std::string line;
          std::getline(in, line);
          int i = 0, j = 0;
          char comma = 0;
          while (in >> i >> comma >> j) simp_design.i.push_back(i), simp_design.j.push_back(j);
        }
        std::size_t structural = 0;
        for (std::size_t q = 0; q < simp_design.i.size(); ++q)
          structural += domain.role(simp_design.i[q], simp_design.j[q]) != CellRole::support;
        sr.mass_ratio = double(structural) / double(domain.structural_cells());
        measure(sr, simp_design, coarse_simp_grid, "simp_" + std::to_string(k));
        simp_rows.push_back(sr);
        simp_panels.push_back({"SIMP, l0 = " + std::to_string(s.lattice.spacing).substr(0, 6) + ": " +
                                   std::to_string(sr.holes) + " holes",
                               simp_design, cells_of(full)});
      }
    }
    print(rows, "mpstopo, filter radius " + std::to_string(radius), thin);
    if (o.simp) {
      print(simp_rows, "SIMP, the same filter radius (iterations in the stages column)", thin);
      if (o.calculix)
        for (std::size_t n = 0; n < rows.size(); ++n)
          std::printf("refinement %d: mpstopo / SIMP volume-normalised compliance %.4f\n", rows[n].refinement,
                      rows[n].normalised / simp_rows[n].normalised);
    }
    if (!o.json.empty()) {
      nlohmann::json j{
          {"scene", o.scene}, {"filter_radius", radius}, {"thin", thin}, {"mpstopo", to_json(rows)}};
      if (o.simp) j["simp"] = to_json(simp_rows);
      std::ofstream(o.json) << j.dump(2) << '\n';
    }
    if (!o.picture.empty()) {
      const std::string spacings =
          std::to_string(rows.size()) + " spacings, filter radius " + std::to_string(radius).substr(0, 5);
      write_design_panels(o.picture, panels, base.name + ": designs at " + spacings);
      if (o.simp) {
        std::filesystem::path simp_picture = o.picture;
        simp_picture.replace_filename(simp_picture.stem().string() + "_simp" +
                                      simp_picture.extension().string());
        write_design_panels(simp_picture, simp_panels, base.name + ": SIMP at " + spacings);
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "length_scale_study: %s\n", e.what());
    return 2;
  }
}
