#include "engine/io/scene_setup.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "engine/model/conditions.h"
#include "engine/model/lattice_extent.h"
#include "engine/model/state_columns.h"
#include "engine/solve/solver_policy.h"

namespace mpstopo {
namespace {

std::string describe(const Box<2>& b) {
  std::ostringstream out;
  out << "box = [" << b.xmin << ", " << b.ymin << ", " << b.xmax << ", " << b.ymax << "]";
  return out.str();
}

std::string describe(const Box<3>& b) {
  std::ostringstream out;
  out << "box = [" << b.xmin << ", " << b.ymin << ", " << b.zmin << ", " << b.xmax << ", " << b.ymax << ", "
      << b.zmax << "]";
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
// particles (or lattice index) need more memory than the machine has: a lower bound from the
// peak resident memory of a small-kinematics static solve (SolverPolicy::bytes_per_particle); a
// domain that needs more than the machine has can only fail later.
template <int Dimension>
void check_domain_fits(const Scene& scene) {
  constexpr double bytes_per_particle = solver_policy<Dimension>.bytes_per_particle;
  const double l0 = scene.lattice.spacing;
  std::ostringstream where;
  where << scene.source << ": [domain] at [lattice] spacing = " << l0 << " m";
  double cells = 0, index_cells = 0;
  bool indexable = true;
  if constexpr (Dimension == 3) {
    for (const Box<3>& b : scene.domain_boxes) {
      const double nx = std::floor((b.xmax - b.xmin) / l0 + 1), ny = std::floor((b.ymax - b.ymin) / l0 + 1),
                   nz = std::floor((b.zmax - b.zmin) / l0 + 1);
      cells += std::max(nx, 0.0) * std::max(ny, 0.0) * std::max(nz, 0.0);
      for (const double v : {b.xmin, b.ymin, b.zmin, b.xmax, b.ymax, b.zmax})
        if (!(std::abs(v / l0) < 1e9))
          throw InputError(scene.source + ": [domain] " + describe(b) +
                           ": expected a box within 10^9 cells of the origin at [lattice] spacing");
    }
  } else {
    const LatticeExtent e = lattice_extent(scene.domain.bounds(l0), l0);
    if (!e.indices_fit)
      throw InputError(where.str() +
                       ": expected a domain within 2^30 cells of the origin in each direction (a cell "
                       "index does not fit a 32-bit integer: a spacing far too small, or a box far from "
                       "the origin)");
    cells = e.cells, index_cells = e.bounding_cells, indexable = e.indexable();
  }
  char count[64];
  std::snprintf(count, sizeof count, "%.3g", cells);
  const double need = cells * bytes_per_particle + index_cells * 4;
  const double have = physical_memory_bytes();
  if (!indexable || (have > 0 && need > have))
    throw InputError(where.str() + ": about " + count + " particles, needing at least " + gigabytes(need) +
                     " (" + std::to_string(int(bytes_per_particle)) + " bytes a particle" +
                     (Dimension == 2 ? ", and 4 a cell of the domain's bounding box" : "") +
                     "), where this machine has " + gigabytes(have) +
                     ": expected a coarser spacing or a smaller domain");
}

// The overlap of two boxes; none if they do not meet.
std::optional<Box<3>> overlap(const Box<3>& a, const Box<3>& b) {
  const Box<3> o{std::max(a.xmin, b.xmin), std::max(a.ymin, b.ymin), std::max(a.zmin, b.zmin),
                 std::min(a.xmax, b.xmax), std::min(a.ymax, b.ymax), std::min(a.zmax, b.zmax)};
  if (o.xmin > o.xmax || o.ymin > o.ymax || o.zmin > o.zmax) return std::nullopt;
  return o;
}

// The cubic lattice's domain within `within` (all of it if none): the union of boxes less the
// void ones.
template <class Real>
void fill_domain_cells(const Scene& scene, Body<Real, 3>& body, const std::optional<Box<3>>& within) {
  const double tolerance = 1e-9 * scene.lattice.spacing;
  const auto in_void = [&](double x, double y, double z) {
    for (const Box<3>& v : scene.void_boxes)
      if (v.contains(x, y, z, tolerance)) return true;
    return false;
  };
  for (const Box<3>& b : scene.domain_boxes)
    if (const std::optional<Box<3>> part = within ? overlap(b, *within) : b)
      body.fill(*part, [&](double x, double y, double z) { return !in_void(x, y, z); });
}

// The cubic lattice's domain: the union of boxes less the void ones, each void box cutting away
// at least one cell centre.
template <class Real>
void fill_domain(const Scene& scene, Body<Real, 3>& body) {
  fill_domain_cells(scene, body, std::nullopt);
  for (std::size_t k = 0; k < scene.void_boxes.size(); ++k) {
    Body<Real, 3> uncut(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                        scene.lattice.surface_correction);
    bool cuts = false;
    for (const Box<3>& b : scene.domain_boxes) {
      const std::optional<Box<3>> both = overlap(b, scene.void_boxes[k]);
      if (!both) continue;
      uncut.fill(*both);
      cuts = cuts || uncut.size() > 0;
    }
    if (!cuts && body.size() > 0)
      throw InputError(scene.source + ": [domain] void box #" + std::to_string(k + 1) + " " +
                       describe(scene.void_boxes[k]) +
                       ": expected a box that cuts away at least one cell centre");
  }
}

// Adds a load to the particles its box selects; how many. A traction acts on each selected
// particle's face (l0 a unit thickness on the square lattice, l0^2 on the cubic one). shared_by:
// the particles a force is shared among, if not those selected (a rank's part of a body shares it
// with the whole body's); 0 for those.
template <class Real, int Dimension>
std::size_t apply_load(Body<Real, Dimension>& body, const Load<Dimension>& load, std::size_t shared_by = 0) {
  if constexpr (Dimension == 2) {
    return load.kind == LoadKind::force ? apply_force(body, load.box, load.value, shared_by)
                                        : apply_traction(body, load.box, load.value);
  } else {
    const std::size_t count = particles_in(body, load.box).size();
    if (count == 0) return 0;
    const double l0 = body.spacing();
    const std::size_t n = shared_by > 0 ? shared_by : count;
    const double scale = load.kind == LoadKind::traction ? l0 * l0 * double(n) : 1.0;
    apply_force(body, load.box, {scale * load.value[0], scale * load.value[1], scale * load.value[2]}, n);
    return count;
  }
}

}  // namespace

template <class Real, int Dimension>
Body<Real, Dimension> build_body(const Scene& scene, BodyBonds bonds) {
  if (scene.lattice.dimension != Dimension)
    throw std::invalid_argument(
        scene.source + ": a scene of [lattice] dimension = " + std::to_string(scene.lattice.dimension) +
        " builds a Body<Real, " + std::to_string(scene.lattice.dimension) + ">");
  check_domain_fits<Dimension>(scene);
  Body<Real, Dimension> body(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                             scene.lattice.surface_correction);
  if constexpr (Dimension == 3)
    fill_domain(scene, body);
  else
    body.fill(scene.domain);
  if (body.size() == 0)
    throw InputError(scene.source + ": [domain]: expected " + (Dimension == 3 ? "boxes" : "shapes") +
                     " that contain at least one cell centre at spacing " +
                     std::to_string(scene.lattice.spacing));
  if constexpr (Dimension == 2) check_selections(scene, body);
  if (bonds == BodyBonds::built) body.rebuild_bonds();
  apply_conditions(scene, body);
  return body;
}

template <class Real, int Dimension>
Body<Real, Dimension> build_body_part(const Scene& scene, const LatticeCell& lo, const LatticeCell& hi,
                                      const std::vector<std::size_t>& whole_load_counts) {
  Body<Real, Dimension> body(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                             scene.lattice.surface_correction);
  if constexpr (Dimension == 3) {
    // A box from lo's lower faces to hi's upper ones holds exactly their centres, as Body::fill
    // rounds.
    const double l0 = scene.lattice.spacing;
    fill_domain_cells(
        scene, body,
        Box<3>{lo.i * l0, lo.j * l0, lo.k * l0, (hi.i + 1) * l0, (hi.j + 1) * l0, (hi.k + 1) * l0});
  } else {
    body.fill(scene.domain, CellClip{{lo.i, lo.j}, {hi.i, hi.j}});
  }
  const SceneConditions<Dimension>& c = scene.conditions<Dimension>();
  for (const Support<Dimension>& support : c.supports) fix(body, support.box, support.fix);
  for (std::size_t l = 0; l < c.loads.size(); ++l) apply_load(body, c.loads[l], whole_load_counts.at(l));
  return body;
}

template <class Real, int Dimension>
std::vector<std::size_t> load_counts(const Scene& scene, const Body<Real, Dimension>& body) {
  std::vector<std::size_t> counts;
  for (const Load<Dimension>& load : scene.conditions<Dimension>().loads)
    counts.push_back(particles_in(body, load.box).size());
  return counts;
}

template <class Real, int Dimension>
void apply_conditions(const Scene& scene, Body<Real, Dimension>& body) {
  const SceneConditions<Dimension>& c = scene.conditions<Dimension>();
  clear_conditions(body);
  for (std::size_t s = 0; s < c.supports.size(); ++s) {
    const Support<Dimension>& sup = c.supports[s];
    if (fix(body, sup.box, sup.fix) == 0)
      throw InputError(scene.source + ": [[support]] #" + std::to_string(s + 1) + " " + describe(sup.box) +
                       ": expected a box that contains particle centres");
  }
  for (std::size_t l = 0; l < c.loads.size(); ++l)
    if (apply_load(body, c.loads[l]) == 0)
      throw InputError(scene.source + ": [[load]] #" + std::to_string(l + 1) + " " +
                       describe(c.loads[l].box) + ": expected a box that contains particle centres");
}

template <class Real, int Dimension>
std::vector<LoadCase> load_cases(const Scene& scene, const Body<Real, Dimension>& full) {
  const SceneConditions<Dimension>& conditions = scene.conditions<Dimension>();
  std::vector<LoadCase> cases;
  for (const Load<Dimension>& load : conditions.loads) {
    if (load.load_case.empty()) return {};
    const auto named = [&](const LoadCase& c) { return c.name == load.load_case; };
    if (std::find_if(cases.begin(), cases.end(), named) == cases.end()) cases.push_back({load.load_case, {}});
  }
  for (LoadCase& c : cases) {
    // The case's loads alone, through the same functions that load the body.
    Body<Real, Dimension> alone = full;
    const auto columns = load_columns(alone.particles);
    for (auto* column : columns) std::fill(column->begin(), column->end(), Real(0));
    for (const Load<Dimension>& load : conditions.loads)
      if (load.load_case == c.name) apply_load(alone, load);
    const auto& p = alone.particles;
    for (std::size_t q = 0; q < alone.size(); ++q) {
      bool loaded = false;
      for (const auto* column : columns) loaded = loaded || (*column)[q] != 0;
      if (!loaded) continue;
      CellLoad l{p.i[q], p.j[q], double(p.load_x[q]), double(p.load_y[q])};
      if constexpr (Dimension == 3) l.k = p.k[q], l.z = double(p.load_z[q]);
      c.loads.push_back(l);
    }
  }
  return cases;
}

template <class Real, int Dimension>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real, Dimension>& body) {
  std::vector<ProbeSelection> out;
  for (const Probe<Dimension>& probe : scene.conditions<Dimension>().probes) {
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

template <class Real, int Dimension>
std::vector<std::string> scene_warnings(const Scene& scene, const Body<Real, Dimension>& body) {
  const SceneConditions<Dimension>& c = scene.conditions<Dimension>();
  std::vector<std::string> out = scene.warnings;
  for (std::size_t l = 0; l < c.loads.size(); ++l)
    if (held_by_supports(body, c.loads[l].box, c.loads[l].value))
      out.push_back(
          scene.source + ": [[load]] #" + std::to_string(l + 1) + " " + describe(c.loads[l].box) +
          ": every particle it loads is fixed in its direction, so the supports take it and nothing "
          "deforms");
  if (scene.solver.analysis == Analysis::dynamic && scene.solver.dynamics.damping_ratio > 0 &&
      c.supports.empty())
    out.push_back(scene.source +
                  ": [solver] damping on a body without supports: a free body has no lowest frequency to set "
                  "the damping by, and the run will report that it cannot damp");
  return out;
}

#define MPSTOPO_SCENE_SETUP(Real, Dimension)                                                      \
  template bool held_by_supports(const Body<Real, Dimension>&, const Box<Dimension>&,             \
                                 const Vector<Dimension>&);                                       \
  template Body<Real, Dimension> build_body<Real, Dimension>(const Scene&, BodyBonds);            \
  template Body<Real, Dimension> build_body_part<Real, Dimension>(                                \
      const Scene&, const LatticeCell&, const LatticeCell&, const std::vector<std::size_t>&);     \
  template std::vector<std::size_t> load_counts(const Scene&, const Body<Real, Dimension>&);      \
  template void apply_conditions(const Scene&, Body<Real, Dimension>&);                           \
  template std::vector<LoadCase> load_cases(const Scene&, const Body<Real, Dimension>&);          \
  template std::vector<ProbeSelection> select_probes(const Scene&, const Body<Real, Dimension>&); \
  template std::vector<std::string> scene_warnings(const Scene&, const Body<Real, Dimension>&);
MPSTOPO_SCENE_SETUP(float, 2)
MPSTOPO_SCENE_SETUP(double, 2)
MPSTOPO_SCENE_SETUP(float, 3)
MPSTOPO_SCENE_SETUP(double, 3)
#undef MPSTOPO_SCENE_SETUP

}  // namespace mpstopo
