#include "engine/model/region.h"

#include <algorithm>
#include <cmath>

#include "engine/model/lattice_extent.h"

namespace mpstopo {
namespace {

double distance_to_segment(double x, double y, const std::array<double, 2>& a,
                           const std::array<double, 2>& b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double len2 = ex * ex + ey * ey;
  const double s = len2 > 0 ? std::clamp(((x - a[0]) * ex + (y - a[1]) * ey) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(x - a[0] - s * ex, y - a[1] - s * ey);
}

bool polygon_contains(const Polygon& poly, double x, double y, double tolerance) {
  const auto& p = poly.points;
  bool inside = false;
  for (std::size_t k = 0, m = p.size() - 1; k < p.size(); m = k++) {
    // On the boundary (within the tolerance) counts as inside, as for a box.
    if (distance_to_segment(x, y, p[m], p[k]) <= tolerance) return true;
    if ((p[k][1] > y) != (p[m][1] > y) &&
        x < p[k][0] + (y - p[k][1]) * (p[m][0] - p[k][0]) / (p[m][1] - p[k][1]))
      inside = !inside;
  }
  return inside;
}

}  // namespace

bool shape_contains(const Shape& shape, double x, double y, double tolerance) {
  if (const Box<2>* b = std::get_if<Box<2>>(&shape)) return b->contains(x, y, tolerance);
  if (const Circle* c = std::get_if<Circle>(&shape))
    return std::hypot(x - c->x, y - c->y) <= c->radius + tolerance;
  return polygon_contains(std::get<Polygon>(shape), x, y, tolerance);
}

Box<2> shape_bounds(const Shape& shape) {
  if (const Box<2>* b = std::get_if<Box<2>>(&shape)) return *b;
  if (const Circle* c = std::get_if<Circle>(&shape))
    return {c->x - c->radius, c->y - c->radius, c->x + c->radius, c->y + c->radius};
  Box<2> b{HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const auto& p : std::get<Polygon>(shape).points)
    b = {std::min(b.xmin, p[0]), std::min(b.ymin, p[1]), std::max(b.xmax, p[0]), std::max(b.ymax, p[1])};
  return b;
}

bool Region::contains_cell(std::int32_t i, std::int32_t j, double x, double y, double tolerance) const {
  bool in = std::binary_search(cells.begin(), cells.end(), CellIndex{i, j});
  for (std::size_t s = 0; !in && s < shapes.size(); ++s) in = shape_contains(shapes[s], x, y, tolerance);
  for (std::size_t s = 0; in && s < cut.size(); ++s) in = !shape_contains(cut[s], x, y, tolerance);
  return in;
}

void Region::normalise() {
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
}

std::vector<Box<2>> Region::bounds(double spacing) const {
  std::vector<Box<2>> out;
  for (const Shape& s : shapes) out.push_back(shape_bounds(s));
  if (!cells.empty()) {
    std::int32_t imin = cells[0].i, imax = imin, jmin = cells[0].j, jmax = jmin;
    for (const CellIndex& c : cells)
      imin = std::min(imin, c.i), imax = std::max(imax, c.i), jmin = std::min(jmin, c.j),
      jmax = std::max(jmax, c.j);
    // The box whose cell centres are exactly those cells' range.
    out.push_back(
        {(imin + 0.5) * spacing, (jmin + 0.5) * spacing, (imax + 0.5) * spacing, (jmax + 0.5) * spacing});
  }
  return out;
}

std::vector<CellIndex> region_cells(const Region& region, double spacing,
                                    const std::optional<CellClip>& clip) {
  const double tol = 1e-9 * spacing;
  std::vector<CellIndex> out;
  for (const Shape& s : region.shapes) {
    const Box<2> b = shape_bounds(s);
    CellRange x = cell_range(b.xmin, b.xmax, spacing), y = cell_range(b.ymin, b.ymax, spacing);
    if (clip) {
      x.first = std::max<double>(x.first, clip->lo.i), x.last = std::min<double>(x.last, clip->hi.i);
      y.first = std::max<double>(y.first, clip->lo.j), y.last = std::min<double>(y.last, clip->hi.j);
    }
    for (auto j = std::int32_t(y.first); j <= std::int32_t(y.last); ++j)
      for (auto i = std::int32_t(x.first); i <= std::int32_t(x.last); ++i)
        if (shape_contains(s, (i + 0.5) * spacing, (j + 0.5) * spacing, tol)) out.push_back({i, j});
  }
  for (const CellIndex& c : region.cells)
    if (!clip || clip->contains(c)) out.push_back(c);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (!region.cut.empty())
    out.erase(std::remove_if(out.begin(), out.end(),
                             [&](const CellIndex& c) {
                               for (const Shape& s : region.cut)
                                 if (shape_contains(s, (c.i + 0.5) * spacing, (c.j + 0.5) * spacing, tol))
                                   return true;
                               return false;
                             }),
              out.end());
  return out;
}

}  // namespace mpstopo
