#include "engine/io/body_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "engine/io/picture.h"
#include "engine/io/solid_view.h"
#include "engine/model/cell_surface.h"
#include "engine/model/conditions.h"
#include "engine/model/probe.h"

namespace mpstopo {
namespace {

PictureOptions options_of(const Scene& scene, const SceneMarks& marks, double spacing,
                          const std::string& title) {
  PictureOptions o;
  o.title = title;
  o.unit = unit_of(scene, "Pa");
  o.length_unit = unit_of(scene, "m");
  o.spacing = spacing;
  o.domain = marks.domain;
  o.supports = marks.supports;
  for (const SceneMarks::Arrow& a : marks.loads) o.loads.push_back({a.x, a.y, a.fx, a.fy});
  return o;
}

// 1, 2 or 5 times a power of ten, at most v (and at least 1).
double round_down_125(double v) {
  if (!(v > 1)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * p <= v) return m * p;
  return p;
}

}  // namespace

template <class Real>
SceneMarks scene_marks(const Scene& scene, const Body<Real, 2>& full) {
  SceneMarks m;
  const auto& p = full.particles;
  for (std::size_t q = 0; q < full.size(); ++q) {
    m.domain.push_back({full.x0(q), full.y0(q)});
    if (p.flags[q] & (fixed_x | fixed_y | fixed_rotation)) m.supports.push_back({full.x0(q), full.y0(q)});
  }
  for (const Load<2>& load : scene.conditions<2>().loads) {
    const std::vector<std::size_t> chosen = particles_in(full, load.box);
    if (chosen.empty()) continue;
    double x = 0, y = 0;
    for (const std::size_t q : chosen) x += full.x0(q), y += full.y0(q);
    m.loads.push_back({x / double(chosen.size()), y / double(chosen.size()), load.value[0], load.value[1]});
  }
  return m;
}

template <class Real>
void write_topology_picture(const std::filesystem::path& file, const Body<Real, 2>& body, const Scene& scene,
                            const SceneMarks& marks, const std::string& what) {
  std::vector<ParticleSquare> squares;
  squares.reserve(body.size());
  for (std::size_t q = 0; q < body.size(); ++q)
    squares.push_back({body.x0(q), body.y0(q), double(body.particles.von_mises[q])});
  write_picture(file, squares, options_of(scene, marks, body.spacing(), scene.name + ": " + what));
}

template <class Real>
double write_deformed_picture(const std::filesystem::path& file, const Body<Real, 2>& body,
                              const Scene& scene, const SceneMarks& marks, const std::string& what,
                              double magnification) {
  const auto& p = body.particles;
  if (!(magnification > 0)) {
    double umax = 0, xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
    for (std::size_t q = 0; q < body.size(); ++q) {
      umax = std::max(umax, std::hypot(double(p.ux[q]), double(p.uy[q])));
      xmin = std::min(xmin, body.x0(q)), xmax = std::max(xmax, body.x0(q));
      ymin = std::min(ymin, body.y0(q)), ymax = std::max(ymax, body.y0(q));
    }
    const double side = std::max(xmax - xmin, ymax - ymin) + body.spacing();
    magnification = umax > 0 && std::isfinite(umax) ? round_down_125(0.05 * side / umax) : 1;
  }
  std::vector<ParticleSquare> squares;
  squares.reserve(body.size());
  for (std::size_t q = 0; q < body.size(); ++q)
    squares.push_back({body.x0(q) + magnification * double(p.ux[q]),
                       body.y0(q) + magnification * double(p.uy[q]), double(p.von_mises[q]),
                       magnification * double(p.theta[q])});
  char scale[64];
  std::snprintf(scale, sizeof scale, magnification == 1 ? "true scale" : "displacements x %g", magnification);
  // The supports do not move; the domain and the load arrows would not line up with the moved squares.
  SceneMarks deformed;
  deformed.supports = marks.supports;
  write_picture(file, squares,
                options_of(scene, deformed, body.spacing(), scene.name + ": " + what + " (" + scale + ")"));
  return magnification;
}

// The cubic lattice's pictures.
namespace {

template <class Real>
std::int32_t middle_layer(const Column<std::int32_t>& layer) {
  if (layer.empty()) return 0;
  const auto [lo, hi] = std::minmax_element(layer.begin(), layer.end());
  return std::int32_t((std::int64_t(*lo) + *hi) / 2);
}

// 5 % of the body's largest side over its largest displacement, rounded down to 1, 2 or 5 times
// a power of ten (1 when the displacements are already that large: true scale).
template <class Real>
double automatic_magnification(const Body<Real, 3>& body) {
  const auto& p = body.particles;
  double umax = 0, side = 0;
  for (const Column<std::int32_t>* c : {&p.i, &p.j, &p.k}) {
    if (c->empty()) break;
    const auto [lo, hi] = std::minmax_element(c->begin(), c->end());
    side = std::max(side, double(*hi - *lo + 1) * body.spacing());
  }
  for (std::size_t q = 0; q < body.size(); ++q)
    umax = std::max(umax, std::hypot(double(p.ux[q]), double(p.uy[q]), double(p.uz[q])));
  return umax > 0 && std::isfinite(umax) ? round_down_125(0.05 * side / umax) : 1;
}

std::string scale_words(double magnification) {
  char scale[64];
  std::snprintf(scale, sizeof scale, magnification == 1 ? "true scale" : "displacements x %g", magnification);
  return scale;
}

}  // namespace

template <class Real>
std::vector<SolidCell> solid_cells(const Body<Real, 3>& body, double m) {
  const auto& p = body.particles;
  const std::vector<std::uint8_t> faces = surface_faces(p.i, p.j, p.k);
  std::vector<SolidCell> cells(body.size());
  // Each lattice vertex of the surface where the surface cells around it put it, on average: cell
  // c moves it rigidly, to x_c + m u_c + R(m theta_c) (v - x_c). So the drawn surface has no seams
  // between cells that turn, and shows their rotations as the shape of the surface.
  struct Sum {
    std::array<double, 3> x{0, 0, 0};
    int count = 0;
  };
  std::unordered_map<std::uint64_t, Sum> vertices;
  const auto vertex_key = [&](std::size_t q, int c) {
    const std::int64_t a = p.i[q] + (c & 1), b = p.j[q] + ((c >> 1) & 1), d = p.k[q] + ((c >> 2) & 1);
    return (std::uint64_t(a + (1 << 20)) << 42) | (std::uint64_t(b + (1 << 20)) << 21) |
           std::uint64_t(d + (1 << 20));
  };
  for (std::size_t q = 0; q < body.size(); ++q) {
    SolidCell& cell = cells[q];
    cell.value = double(p.von_mises[q]);
    cell.surface_faces = faces[q];
    cell.support = p.flags[q] & ParticleFlags<3>::support;
    if (!faces[q]) continue;
    const std::array<double, 3> centre{body.x0(q) + m * double(p.ux[q]), body.y0(q) + m * double(p.uy[q]),
                                       body.z0(q) + m * double(p.uz[q])};
    cell.corners =
        cube_corners(centre, body.spacing(), {m * double(p.tx[q]), m * double(p.ty[q]), m * double(p.tz[q])});
    for (int c = 0; c < 8; ++c) {
      Sum& v = vertices[vertex_key(q, c)];
      for (int a = 0; a < 3; ++a) v.x[std::size_t(a)] += cell.corners[std::size_t(c)][std::size_t(a)];
      ++v.count;
    }
  }
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (!faces[q]) continue;
    for (int c = 0; c < 8; ++c) {
      const Sum& v = vertices[vertex_key(q, c)];
      for (int a = 0; a < 3; ++a)
        cells[q].corners[std::size_t(c)][std::size_t(a)] = v.x[std::size_t(a)] / v.count;
    }
  }
  return cells;
}

template <class Real>
double write_solid_picture(const std::filesystem::path& file, const Body<Real, 3>& body, const Scene& scene,
                           const std::string& what, double magnification, bool deformed) {
  const auto& p = body.particles;
  const double m = !deformed ? 0 : magnification > 0 ? magnification : automatic_magnification(body);
  const std::vector<SolidCell> cells = solid_cells(body, m);
  SolidViewOptions o;
  o.spacing = body.spacing();
  o.unit = unit_of(scene, "Pa");
  o.box_lo = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
  o.box_hi = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t q = 0; q < body.size(); ++q) {
    const std::array<double, 3> x0{body.x0(q), body.y0(q), body.z0(q)};
    for (int a = 0; a < 3; ++a) {
      o.box_lo[std::size_t(a)] =
          std::min(o.box_lo[std::size_t(a)], x0[std::size_t(a)] - 0.5 * body.spacing());
      o.box_hi[std::size_t(a)] =
          std::max(o.box_hi[std::size_t(a)], x0[std::size_t(a)] + 0.5 * body.spacing());
    }
  }
  for (const Load<3>& load : scene.conditions<3>().loads) {
    const std::vector<std::size_t> chosen = particles_in(body, load.box);
    if (chosen.empty()) continue;
    std::array<double, 3> at{0, 0, 0};
    const Column<Real>* const u[3] = {&p.ux, &p.uy, &p.uz};
    for (const std::size_t q : chosen)
      for (int a = 0; a < 3; ++a)
        at[std::size_t(a)] += ((a == 0   ? body.x0(q)
                                : a == 1 ? body.y0(q)
                                         : body.z0(q)) +
                               m * double((*u[a])[q])) /
                              double(chosen.size());
    o.loads.push_back({at, {load.value[0], load.value[1], load.value[2]}});
  }
  o.title = scene.name + ": " + what + (deformed ? " (" + scale_words(m) + ")" : "");
  write_solid_view(file, cells, o);
  return m;
}

template <class Real>
double write_section_picture(const std::filesystem::path& file, const Body<Real, 3>& body, const Scene& scene,
                             int normal, const std::string& what, double magnification) {
  const auto& p = body.particles;
  const Column<std::int32_t>& layer_of = normal == 0 ? p.i : normal == 1 ? p.j : p.k;
  const std::int32_t layer = middle_layer<Real>(layer_of);
  const double m = magnification > 0 ? magnification : automatic_magnification(body);
  // The page's axes: (z, y) for a section normal to x, (x, z) normal to y, (x, y) normal to z; a
  // positive rotation about x or y turns the page's vertical towards its horizontal (clockwise).
  const int across = normal == 0 ? 2 : 0, along = normal == 1 ? 2 : 1;
  const Column<Real>* const u[3] = {&p.ux, &p.uy, &p.uz};
  const Column<Real>* const turn[3] = {&p.tx, &p.ty, &p.tz};
  const auto x0 = [&](std::size_t q, int axis) {
    return axis == 0 ? body.x0(q) : axis == 1 ? body.y0(q) : body.z0(q);
  };
  std::vector<ParticleSquare> squares;
  PictureOptions o;
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (layer_of[q] != layer) continue;
    squares.push_back({x0(q, across) + m * double((*u[across])[q]), x0(q, along) + m * double((*u[along])[q]),
                       double(p.von_mises[q]), (normal == 2 ? m : -m) * double((*turn[normal])[q])});
    if (p.flags[q] & ParticleFlags<3>::support) o.supports.push_back({x0(q, across), x0(q, along)});
  }
  const char* const names[3] = {"x", "y", "z"};
  char section[64];
  std::snprintf(section, sizeof section, "section %s = %g", names[normal], (layer + 0.5) * body.spacing());
  o.title = scene.name + ": " + what + " (" + section + ", " + scale_words(m) + ")";
  o.unit = unit_of(scene, "Pa");
  o.length_unit = unit_of(scene, "m");
  o.spacing = body.spacing();
  o.x_axis = names[across];
  o.y_axis = names[along];
  write_picture(file, squares, o);
  return m;
}

template std::vector<SolidCell> solid_cells(const Body<float, 3>&, double);
template std::vector<SolidCell> solid_cells(const Body<double, 3>&, double);
template double write_solid_picture(const std::filesystem::path&, const Body<float, 3>&, const Scene&,
                                    const std::string&, double, bool);
template double write_solid_picture(const std::filesystem::path&, const Body<double, 3>&, const Scene&,
                                    const std::string&, double, bool);
template double write_section_picture(const std::filesystem::path&, const Body<float, 3>&, const Scene&, int,
                                      const std::string&, double);
template double write_section_picture(const std::filesystem::path&, const Body<double, 3>&, const Scene&, int,
                                      const std::string&, double);
template SceneMarks scene_marks(const Scene&, const Body<float, 2>&);
template SceneMarks scene_marks(const Scene&, const Body<double, 2>&);
template void write_topology_picture(const std::filesystem::path&, const Body<float, 2>&, const Scene&,
                                     const SceneMarks&, const std::string&);
template void write_topology_picture(const std::filesystem::path&, const Body<double, 2>&, const Scene&,
                                     const SceneMarks&, const std::string&);
template double write_deformed_picture(const std::filesystem::path&, const Body<float, 2>&, const Scene&,
                                       const SceneMarks&, const std::string&, double);
template double write_deformed_picture(const std::filesystem::path&, const Body<double, 2>&, const Scene&,
                                       const SceneMarks&, const std::string&, double);

}  // namespace mpstopo
