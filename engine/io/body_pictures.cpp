#include "engine/io/body_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/io/picture.h"
#include "engine/model/conditions.h"
#include "engine/model/conditions_3d.h"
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
SceneMarks scene_marks(const Scene& scene, const Body<Real>& full) {
  SceneMarks m;
  const auto& p = full.particles;
  for (std::size_t q = 0; q < full.size(); ++q) {
    m.domain.push_back({full.x0(q), full.y0(q)});
    if (p.flags[q] & (fixed_x | fixed_y | fixed_rotation)) m.supports.push_back({full.x0(q), full.y0(q)});
  }
  for (const Load& load : scene.loads) {
    const std::vector<std::size_t> chosen = particles_in(full, load.box);
    if (chosen.empty()) continue;
    double x = 0, y = 0;
    for (const std::size_t q : chosen) x += full.x0(q), y += full.y0(q);
    m.loads.push_back({x / double(chosen.size()), y / double(chosen.size()), load.x, load.y});
  }
  return m;
}

template <class Real>
void write_topology_picture(const std::filesystem::path& file, const Body<Real>& body, const Scene& scene,
                            const SceneMarks& marks, const std::string& what) {
  std::vector<ParticleSquare> squares;
  squares.reserve(body.size());
  for (std::size_t q = 0; q < body.size(); ++q)
    squares.push_back({body.x0(q), body.y0(q), double(body.particles.von_mises[q])});
  write_picture(file, squares, options_of(scene, marks, body.spacing(), scene.name + ": " + what));
}

template <class Real>
double write_deformed_picture(const std::filesystem::path& file, const Body<Real>& body, const Scene& scene,
                              const SceneMarks& marks, const std::string& what, double magnification) {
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

// The cubic lattice's picture for now: the section of particles at the body's middle layer in z,
// seen along z.
namespace {

template <class Real>
std::int32_t middle_layer(const Body3<Real>& body) {
  if (body.size() == 0) return 0;
  const auto [lo, hi] = std::minmax_element(body.particles.k.begin(), body.particles.k.end());
  return std::int32_t((std::int64_t(*lo) + *hi) / 2);
}

}  // namespace

template <class Real>
SceneMarks scene_marks(const Scene& scene, const Body3<Real>& full) {
  SceneMarks m;
  const auto& p = full.particles;
  const std::int32_t layer = middle_layer(full);
  for (std::size_t q = 0; q < full.size(); ++q) {
    if (p.k[q] != layer) continue;
    m.domain.push_back({full.x0(q), full.y0(q)});
    if (p.flags[q] & fixed_dof_3d) m.supports.push_back({full.x0(q), full.y0(q)});
  }
  for (const Load3& load : scene.solid.loads) {
    const std::vector<std::size_t> chosen = particles_in(full, load.box);
    if (chosen.empty()) continue;
    double x = 0, y = 0;
    for (const std::size_t q : chosen) x += full.x0(q), y += full.y0(q);
    m.loads.push_back({x / double(chosen.size()), y / double(chosen.size()), load.value[0], load.value[1]});
  }
  return m;
}

template <class Real>
double write_deformed_picture(const std::filesystem::path& file, const Body3<Real>& body, const Scene& scene,
                              const SceneMarks& marks, const std::string& what, double magnification) {
  const auto& p = body.particles;
  const std::int32_t layer = middle_layer(body);
  if (!(magnification > 0)) {
    double umax = 0, side = 0;
    for (int a = 0; a < 3; ++a) {
      const Column<std::int32_t>& c = a == 0 ? p.i : a == 1 ? p.j : p.k;
      if (c.empty()) break;
      const auto [lo, hi] = std::minmax_element(c.begin(), c.end());
      side = std::max(side, double(*hi - *lo + 1) * body.spacing());
    }
    for (std::size_t q = 0; q < body.size(); ++q)
      umax = std::max(umax, std::hypot(double(p.ux[q]), double(p.uy[q]), double(p.uz[q])));
    magnification = umax > 0 && std::isfinite(umax) ? round_down_125(0.05 * side / umax) : 1;
  }
  std::vector<ParticleSquare> squares;
  for (std::size_t q = 0; q < body.size(); ++q)
    if (p.k[q] == layer)
      squares.push_back({body.x0(q) + magnification * double(p.ux[q]),
                         body.y0(q) + magnification * double(p.uy[q]), double(p.von_mises[q]),
                         magnification * double(p.tz[q])});
  char scale[96];
  std::snprintf(scale, sizeof scale,
                magnification == 1 ? "section z = %g, true scale" : "section z = %g, displacements x %g",
                (layer + 0.5) * body.spacing(), magnification);
  SceneMarks deformed;
  deformed.supports = marks.supports;
  write_picture(file, squares,
                options_of(scene, deformed, body.spacing(), scene.name + ": " + what + " (" + scale + ")"));
  return magnification;
}

template SceneMarks scene_marks(const Scene&, const Body3<float>&);
template SceneMarks scene_marks(const Scene&, const Body3<double>&);
template double write_deformed_picture(const std::filesystem::path&, const Body3<float>&, const Scene&,
                                       const SceneMarks&, const std::string&, double);
template double write_deformed_picture(const std::filesystem::path&, const Body3<double>&, const Scene&,
                                       const SceneMarks&, const std::string&, double);
template SceneMarks scene_marks(const Scene&, const Body<float>&);
template SceneMarks scene_marks(const Scene&, const Body<double>&);
template void write_topology_picture(const std::filesystem::path&, const Body<float>&, const Scene&,
                                     const SceneMarks&, const std::string&);
template void write_topology_picture(const std::filesystem::path&, const Body<double>&, const Scene&,
                                     const SceneMarks&, const std::string&);
template double write_deformed_picture(const std::filesystem::path&, const Body<float>&, const Scene&,
                                       const SceneMarks&, const std::string&, double);
template double write_deformed_picture(const std::filesystem::path&, const Body<double>&, const Scene&,
                                       const SceneMarks&, const std::string&, double);

}  // namespace mpstopo
