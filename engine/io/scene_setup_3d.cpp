#include "engine/io/scene_setup_3d.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "engine/model/conditions.h"
#include "engine/solve/solver_policy.h"

namespace mpstopo {
namespace {

std::string describe(const Box<3>& b) {
  std::ostringstream out;
  out << "box = [" << b.xmin << ", " << b.ymin << ", " << b.zmin << ", " << b.xmax << ", " << b.ymax << ", "
      << b.zmax << "]";
  return out.str();
}

// Peak resident memory of a small-kinematics static 3D solve, bytes a particle
// (engine/solve/solver_policy.h); finite kinematics needs far more. A lower bound, checked before
// anything is allocated: a domain that needs more than the machine has can only fail later.
constexpr double bytes_per_particle_3d = solver_policy<3>.bytes_per_particle;

void check_domain_fits(const Scene& scene) {
  const double l0 = scene.lattice.spacing;
  double cells = 0;
  for (const Box<3>& b : scene.solid.boxes) {
    const double nx = std::floor((b.xmax - b.xmin) / l0 + 1), ny = std::floor((b.ymax - b.ymin) / l0 + 1),
                 nz = std::floor((b.zmax - b.zmin) / l0 + 1);
    cells += std::max(nx, 0.0) * std::max(ny, 0.0) * std::max(nz, 0.0);
    for (const double v : {b.xmin, b.ymin, b.zmin, b.xmax, b.ymax, b.zmax})
      if (!(std::abs(v / l0) < 1e9))
        throw InputError(scene.source + ": [domain] " + describe(b) +
                         ": expected a box within 10^9 cells of the origin at [lattice] spacing");
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  const double have = pages > 0 && page > 0 ? double(pages) * double(page) : 0;
  if (have > 0 && cells * bytes_per_particle_3d > have) {
    char text[200];
    std::snprintf(
        text, sizeof text,
        ": [domain]: about %.3g particles, needing at least %.3g GB where this machine has %.3g GB: "
        "expected a coarser spacing or a smaller domain",
        cells, cells * bytes_per_particle_3d / 1e9, have / 1e9);
    throw InputError(scene.source + text);
  }
}

// Adds a load to the particles its box selects; false when it selects none. A traction acts on
// each selected particle's face of l0^2: the force it makes is the total.
template <class Real>
bool apply_load(Body<Real, 3>& body, const Load3& load, double spacing) {
  const std::size_t count = particles_in(body, load.box).size();
  if (count == 0) return false;
  const double scale = load.kind == Load3::Kind::traction ? spacing * spacing * double(count) : 1.0;
  apply_force(body, load.box, {scale * load.value[0], scale * load.value[1], scale * load.value[2]});
  return true;
}

}  // namespace

template <class Real>
Body<Real, 3> build_body_3d(const Scene& scene) {
  check_domain_fits(scene);
  const SolidScene& s = scene.solid;
  Body<Real, 3> body(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                     scene.lattice.surface_correction);
  const double tolerance = 1e-9 * scene.lattice.spacing;
  const auto in_void = [&](double x, double y, double z) {
    for (const Box<3>& v : s.void_boxes)
      if (v.contains(x, y, z, tolerance)) return true;
    return false;
  };
  for (const Box<3>& b : s.boxes)
    body.fill(b, [&](double x, double y, double z) { return !in_void(x, y, z); });
  if (body.size() == 0)
    throw InputError(scene.source +
                     ": [domain]: expected boxes that contain at least one cell centre at spacing " +
                     std::to_string(scene.lattice.spacing));
  for (std::size_t k = 0; k < s.void_boxes.size(); ++k) {
    Body<Real, 3> uncut(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                        scene.lattice.surface_correction);
    bool cuts = false;
    for (const Box<3>& b : s.boxes) {
      const Box<3>& v = s.void_boxes[k];
      const Box<3> overlap{std::max(b.xmin, v.xmin), std::max(b.ymin, v.ymin), std::max(b.zmin, v.zmin),
                           std::min(b.xmax, v.xmax), std::min(b.ymax, v.ymax), std::min(b.zmax, v.zmax)};
      if (overlap.xmin > overlap.xmax || overlap.ymin > overlap.ymax || overlap.zmin > overlap.zmax) continue;
      uncut.fill(overlap);
      cuts = cuts || uncut.size() > 0;
    }
    if (!cuts)
      throw InputError(scene.source + ": [domain] void box #" + std::to_string(k + 1) + " " +
                       describe(s.void_boxes[k]) +
                       ": expected a box that cuts away at least one cell centre");
  }
  body.rebuild_bonds();
  for (std::size_t k = 0; k < s.supports.size(); ++k)
    if (fix(body, s.supports[k].box, s.supports[k].fix) == 0)
      throw InputError(scene.source + ": [[support]] #" + std::to_string(k + 1) + " " +
                       describe(s.supports[k].box) + ": expected a box that contains particle centres");
  for (std::size_t k = 0; k < s.loads.size(); ++k)
    if (!apply_load(body, s.loads[k], scene.lattice.spacing))
      throw InputError(scene.source + ": [[load]] #" + std::to_string(k + 1) + " " +
                       describe(s.loads[k].box) + ": expected a box that contains particle centres");
  return body;
}

template <class Real>
std::vector<LoadCase> load_cases(const Scene& scene, const Body<Real, 3>& full) {
  std::vector<LoadCase> cases;
  for (const Load3& load : scene.solid.loads) {
    if (load.load_case.empty()) return {};
    const auto named = [&](const LoadCase& c) { return c.name == load.load_case; };
    if (std::find_if(cases.begin(), cases.end(), named) == cases.end()) cases.push_back({load.load_case, {}});
  }
  for (LoadCase& c : cases) {
    // The case's loads alone, through the same function that loads the body.
    Body<Real, 3> alone = full;
    auto& p = alone.particles;
    for (auto* column : {&p.load_x, &p.load_y, &p.load_z}) std::fill(column->begin(), column->end(), Real(0));
    for (const Load3& load : scene.solid.loads)
      if (load.load_case == c.name) apply_load(alone, load, scene.lattice.spacing);
    for (std::size_t q = 0; q < alone.size(); ++q)
      if (p.load_x[q] != 0 || p.load_y[q] != 0 || p.load_z[q] != 0)
        c.loads.push_back(
            {p.i[q], p.j[q], double(p.load_x[q]), double(p.load_y[q]), p.k[q], double(p.load_z[q])});
  }
  return cases;
}

template <class Real>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real, 3>& body) {
  std::vector<ProbeSelection> out;
  for (const Probe3& probe : scene.solid.probes) {
    ProbeSelection p{probe.name, particles_in(body, probe.box)};
    if (p.particles.empty())
      throw InputError(scene.source + ": [[probe]] name = \"" + probe.name + "\" " + describe(probe.box) +
                       ": expected a box that contains particle centres");
    out.push_back(std::move(p));
  }
  return out;
}

template <class Real>
std::vector<std::string> scene_warnings(const Scene& scene, const Body<Real, 3>& body) {
  std::vector<std::string> out = scene.warnings;
  for (std::size_t l = 0; l < scene.solid.loads.size(); ++l) {
    const Load3& load = scene.solid.loads[l];
    if (held_by_supports(body, load.box, load.value))
      out.push_back(held_load_warning(scene, l + 1, describe(load.box)));
  }
  if (scene.solver.analysis == Analysis::dynamic && scene.solver.dynamics.damping_ratio > 0 &&
      scene.solid.supports.empty())
    out.push_back(undamped_free_body_warning(scene));
  return out;
}

template Body<float, 3> build_body_3d(const Scene&);
template Body<double, 3> build_body_3d(const Scene&);
template std::vector<LoadCase> load_cases(const Scene&, const Body<float, 3>&);
template std::vector<LoadCase> load_cases(const Scene&, const Body<double, 3>&);
template std::vector<ProbeSelection> select_probes(const Scene&, const Body<float, 3>&);
template std::vector<ProbeSelection> select_probes(const Scene&, const Body<double, 3>&);
template std::vector<std::string> scene_warnings(const Scene&, const Body<float, 3>&);
template std::vector<std::string> scene_warnings(const Scene&, const Body<double, 3>&);

}  // namespace mpstopo
