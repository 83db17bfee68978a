#include "engine/io/scene_setup.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "engine/model/lattice_extent.h"
#include "engine/solve/solver_policy.h"

namespace mpstopo {
namespace {

std::string describe(const Box<2>& b) {
  std::ostringstream out;
  out << "box = [" << b.xmin << ", " << b.ymin << ", " << b.xmax << ", " << b.ymax << "]";
  return out.str();
}

std::string describe(const Shape& shape) {
  std::ostringstream out;
  if (const Box<2>* b = std::get_if<Box<2>>(&shape)) {
    out << describe(*b);
  } else if (const Circle* c = std::get_if<Circle>(&shape)) {
    out << "circle [" << c->x << ", " << c->y << ", " << c->radius << "]";
  } else {
    const Polygon& poly = std::get<Polygon>(shape);
    out << "polygon of " << poly.points.size() << " points from [" << poly.points[0][0] << ", "
        << poly.points[0][1] << "]";
  }
  return out.str();
}

// A void shape that cuts away no cell of the domain, or a frozen shape that holds no particle,
// is most likely a typing error (a box in the wrong unit, say), as a support that fixes nothing is.
template <class Real>
void check_selections(const Scene& scene, const Body<Real, 2>& body) {
  const double tol = 1e-9 * scene.lattice.spacing;
  if (!scene.domain.cut.empty()) {
    Region uncut = scene.domain;
    uncut.cut.clear();
    const std::vector<CellIndex> cells = region_cells(uncut, scene.lattice.spacing);
    const double l0 = scene.lattice.spacing;
    for (std::size_t k = 0; k < scene.domain.cut.size(); ++k) {
      const Shape& cut = scene.domain.cut[k];
      // The shape's bounding box first: a polygon's test costs its points.
      const Box<2> around = shape_bounds(cut);
      const bool cuts = std::any_of(cells.begin(), cells.end(), [&](const CellIndex& c) {
        const double x = (c.i + 0.5) * l0, y = (c.j + 0.5) * l0;
        return around.contains(x, y, tol) && shape_contains(cut, x, y, tol);
      });
      if (!cuts)
        throw InputError(scene.source + ": [domain] void shape #" + std::to_string(k + 1) + " " +
                         describe(cut) +
                         ": expected a shape that cuts away at least one cell centre of the domain");
    }
  }
  if (!scene.optimize) return;
  const std::vector<Shape>& frozen = scene.optimize->frozen.shapes;
  for (std::size_t k = 0; k < frozen.size(); ++k) {
    bool holds = false;
    const Box<2> around = shape_bounds(frozen[k]);
    for (std::size_t q = 0; q < body.size() && !holds; ++q)
      holds = around.contains(body.x0(q), body.y0(q), tol) &&
              shape_contains(frozen[k], body.x0(q), body.y0(q), tol);
    if (!holds)
      throw InputError(scene.source + ": [optimize] frozen shape #" + std::to_string(k + 1) + " " +
                       describe(frozen[k]) + ": expected a shape that contains particle centres");
  }
}

// Peak resident memory of a static solve, bytes a particle (engine/solve/solver_policy.h; measured
// for the 10^6-particle plate); an optimisation needs more. A lower bound: a domain that needs
// more than the machine has can only fail later.
constexpr double bytes_per_particle = solver_policy<2>.bytes_per_particle;

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0;
}

std::string gigabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  return buf;
}

// Refuses, before anything is allocated, a domain whose cell indices do not fit or whose
// particles (or lattice index) need more memory than the machine has.
void check_domain_fits(const Scene& scene) {
  const LatticeExtent e = lattice_extent(scene.domain.bounds(scene.lattice.spacing), scene.lattice.spacing);
  std::ostringstream where;
  where << scene.source << ": [domain] at [lattice] spacing = " << scene.lattice.spacing << " m";
  if (!e.indices_fit)
    throw InputError(where.str() +
                     ": expected a domain within 2^30 cells of the origin in each direction (a cell "
                     "index does not fit a 32-bit integer: a spacing far too small, or a box far from "
                     "the origin)");
  char count[64];
  std::snprintf(count, sizeof count, "%.3g", e.cells);
  const double need = e.cells * bytes_per_particle + e.bounding_cells * 4;
  const double have = physical_memory_bytes();
  if (!e.indexable() || (have > 0 && need > have))
    throw InputError(
        where.str() + ": about " + count + " particles, needing at least " + gigabytes(need) + " (" +
        std::to_string(int(bytes_per_particle)) +
        " bytes a particle, and 4 a cell of the domain's bounding box), where this machine has " +
        gigabytes(have) + ": expected a coarser spacing or a smaller domain");
}

}  // namespace

template <class Real>
Body<Real, 2> build_body(const Scene& scene) {
  if (scene.lattice.dimension != 2)
    throw std::invalid_argument(scene.source +
                                ": a 3D scene builds a Body<Real, 3> (build_body_3d), not a Body<Real, 2>");
  check_domain_fits(scene);
  Body<Real, 2> body(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                     scene.lattice.surface_correction);
  body.fill(scene.domain);
  if (body.size() == 0)
    throw InputError(scene.source +
                     ": [domain]: expected shapes that contain at least one "
                     "cell centre at spacing " +
                     std::to_string(scene.lattice.spacing));
  check_selections(scene, body);
  body.rebuild_bonds();
  apply_conditions(scene, body);
  return body;
}

template <class Real>
void apply_conditions(const Scene& scene, Body<Real, 2>& body) {
  clear_conditions(body);
  for (std::size_t s = 0; s < scene.supports.size(); ++s) {
    const Support& sup = scene.supports[s];
    if (fix(body, sup.box, sup.fix) == 0)
      throw InputError(scene.source + ": [[support]] #" + std::to_string(s + 1) + " " + describe(sup.box) +
                       ": expected a box that contains particle centres");
  }
  for (std::size_t l = 0; l < scene.loads.size(); ++l) {
    const Load& load = scene.loads[l];
    const std::size_t chosen = load.kind == Load::Kind::force
                                   ? apply_force(body, load.box, {load.x, load.y})
                                   : apply_traction(body, load.box, {load.x, load.y});
    if (chosen == 0)
      throw InputError(scene.source + ": [[load]] #" + std::to_string(l + 1) + " " + describe(load.box) +
                       ": expected a box that contains particle centres");
  }
}

template <class Real>
std::vector<LoadCase> load_cases(const Scene& scene, const Body<Real, 2>& full) {
  std::vector<LoadCase> cases;
  for (const Load& load : scene.loads) {
    if (load.load_case.empty()) return {};
    const auto named = [&](const LoadCase& c) { return c.name == load.load_case; };
    if (std::find_if(cases.begin(), cases.end(), named) == cases.end()) cases.push_back({load.load_case, {}});
  }
  for (LoadCase& c : cases) {
    // The case's loads alone, through the same functions that load the body.
    Body<Real, 2> alone = full;
    std::fill(alone.particles.load_x.begin(), alone.particles.load_x.end(), Real(0));
    std::fill(alone.particles.load_y.begin(), alone.particles.load_y.end(), Real(0));
    for (const Load& load : scene.loads)
      if (load.load_case == c.name) {
        if (load.kind == Load::Kind::force)
          apply_force(alone, load.box, {load.x, load.y});
        else
          apply_traction(alone, load.box, {load.x, load.y});
      }
    const auto& p = alone.particles;
    for (std::size_t q = 0; q < alone.size(); ++q)
      if (p.load_x[q] != 0 || p.load_y[q] != 0)
        c.loads.push_back({p.i[q], p.j[q], double(p.load_x[q]), double(p.load_y[q])});
  }
  return cases;
}

template <class Real>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real, 2>& body) {
  std::vector<ProbeSelection> out;
  for (const Probe& probe : scene.probes) {
    auto chosen = particles_in(body, probe.box);
    if (chosen.empty())
      throw InputError(scene.source + ": [[probe]] name = \"" + probe.name + "\" " + describe(probe.box) +
                       ": expected a box that contains particle centres");
    out.push_back({probe.name, std::move(chosen)});
  }
  return out;
}

template <class Real, int Dimension>
bool held_by_supports(const Body<Real, Dimension>& body, const Box<Dimension>& box,
                      const Vector<Dimension>& load) {
  bool all_held = true;
  for (const std::size_t q : particles_in(body, box))
    for (int d = 0; d < Dimension; ++d)
      all_held = all_held && (load[std::size_t(d)] == 0 || body.particles.is_fixed(q, d));
  return all_held;
}

std::string held_load_warning(const Scene& scene, std::size_t number, const std::string& box) {
  return scene.source + ": [[load]] #" + std::to_string(number) + " " + box +
         ": every particle it loads is fixed in its direction, so the supports take it and nothing deforms";
}

std::string undamped_free_body_warning(const Scene& scene) {
  return scene.source +
         ": [solver] damping on a body without supports: a free body has no lowest frequency to set the "
         "damping by, and the run will report that it cannot damp";
}

template <class Real>
std::vector<std::string> scene_warnings(const Scene& scene, const Body<Real, 2>& body) {
  std::vector<std::string> out = scene.warnings;
  for (std::size_t l = 0; l < scene.loads.size(); ++l) {
    const Load& load = scene.loads[l];
    if (held_by_supports(body, load.box, {load.x, load.y}))
      out.push_back(held_load_warning(scene, l + 1, describe(load.box)));
  }
  if (scene.solver.analysis == Analysis::dynamic && scene.solver.dynamics.damping_ratio > 0 &&
      scene.supports.empty())
    out.push_back(undamped_free_body_warning(scene));
  return out;
}

template bool held_by_supports(const Body<float, 2>&, const Box<2>&, const Vector<2>&);
template bool held_by_supports(const Body<double, 2>&, const Box<2>&, const Vector<2>&);
template bool held_by_supports(const Body<float, 3>&, const Box<3>&, const Vector<3>&);
template bool held_by_supports(const Body<double, 3>&, const Box<3>&, const Vector<3>&);
template Body<float, 2> build_body(const Scene&);
template Body<double, 2> build_body(const Scene&);
template void apply_conditions(const Scene&, Body<float, 2>&);
template void apply_conditions(const Scene&, Body<double, 2>&);
template std::vector<ProbeSelection> select_probes(const Scene&, const Body<float, 2>&);
template std::vector<LoadCase> load_cases(const Scene&, const Body<float, 2>&);
template std::vector<LoadCase> load_cases(const Scene&, const Body<double, 2>&);
template std::vector<std::string> scene_warnings(const Scene&, const Body<float, 2>&);
template std::vector<std::string> scene_warnings(const Scene&, const Body<double, 2>&);
template std::vector<ProbeSelection> select_probes(const Scene&, const Body<double, 2>&);

}  // namespace mpstopo
