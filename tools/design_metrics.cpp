#include "tools/design_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/model/cell_outline.h"
#include "engine/model/distance_transform.h"

namespace mpstopo::metrics {

CellGrid grid_of(const DesignCells& cells, double x0, double y0, double w, double h) {
  CellGrid g;
  g.spacing = cells.spacing;
  g.i0 = int(std::lround(x0 / cells.spacing));
  g.j0 = int(std::lround(y0 / cells.spacing));
  g.width = int(std::lround(w / cells.spacing));
  g.height = int(std::lround(h / cells.spacing));
  g.solid.assign(std::size_t(g.width) * std::size_t(g.height), 0);
  for (std::size_t k = 0; k < cells.i.size(); ++k) {
    const int a = cells.i[k] - g.i0, b = cells.j[k] - g.j0;
    if (a >= 0 && b >= 0 && a < g.width && b < g.height)
      g.solid[std::size_t(b) * std::size_t(g.width) + std::size_t(a)] = 1;
  }
  return g;
}

std::size_t holes(const DesignCells& cells) {
  return cell_outline(cells.i.data(), cells.j.data(), cells.i.size(), false).holes();
}

std::vector<double> local_thickness(const CellGrid& grid, int refine, const std::vector<char>* counted) {
  // The refined grid with a margin of void around it.
  const int w = grid.width * refine + 2, h = grid.height * refine + 2;
  std::vector<char> solid(std::size_t(w) * std::size_t(h), 0), empty(solid.size(), 1);
  for (int b = 0; b < grid.height; ++b)
    for (int a = 0; a < grid.width; ++a)
      if (grid.solid[std::size_t(b) * std::size_t(grid.width) + std::size_t(a)])
        for (int y = 0; y < refine; ++y)
          for (int x = 0; x < refine; ++x) {
            const std::size_t at =
                std::size_t(1 + b * refine + y) * std::size_t(w) + std::size_t(1 + a * refine + x);
            solid[at] = 1, empty[at] = 0;
          }
  // The radius of the largest disk centred at each subcell that holds no void: the distance to
  // the nearest void subcell's centre, less half a subcell (to its edge).
  const std::vector<double> d2 = squared_distance_to_marked(empty, w, h);
  std::vector<double> radius(solid.size(), 0.0);
  for (std::size_t at = 0; at < solid.size(); ++at)
    if (solid[at]) radius[at] = std::sqrt(d2[at]) - 0.5;
  // Disks contained in a neighbour's add nothing: only the others are painted, largest first.
  std::vector<std::size_t> centres;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const std::size_t at = std::size_t(y) * std::size_t(w) + std::size_t(x);
      if (!solid[at]) continue;
      bool contained = false;
      for (int dy = -1; dy <= 1 && !contained; ++dy)
        for (int dx = -1; dx <= 1 && !contained; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const std::size_t n = std::size_t(y + dy) * std::size_t(w) + std::size_t(x + dx);
          contained = solid[n] && radius[n] >= radius[at] + std::hypot(double(dx), double(dy)) - 1e-12;
        }
      if (!contained) centres.push_back(at);
    }
  std::stable_sort(centres.begin(), centres.end(),
                   [&](std::size_t a, std::size_t b) { return radius[a] > radius[b]; });
  std::vector<double> thickness(solid.size(), 0.0);
  for (const std::size_t c : centres) {
    const double r = radius[c];
    const int cx = int(c % std::size_t(w)), cy = int(c / std::size_t(w)), reach = int(std::floor(r));
    const double diameter = 2 * r + 1;  // subcells: the disk's centre subcell spans one
    for (int y = std::max(0, cy - reach); y <= std::min(h - 1, cy + reach); ++y)
      for (int x = std::max(0, cx - reach); x <= std::min(w - 1, cx + reach); ++x) {
        const std::size_t at = std::size_t(y) * std::size_t(w) + std::size_t(x);
        if (double(x - cx) * (x - cx) + double(y - cy) * (y - cy) <= r * r + 1e-9)
          thickness[at] = std::max(thickness[at], diameter);
      }
  }
  std::vector<double> out;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const std::size_t at = std::size_t(y) * std::size_t(w) + std::size_t(x);
      if (!solid[at]) continue;
      const std::size_t cell =
          std::size_t((y - 1) / refine) * std::size_t(grid.width) + std::size_t((x - 1) / refine);
      if (counted && !(*counted)[cell]) continue;
      out.push_back(std::max(thickness[at], 1.0) * grid.spacing / refine);
    }
  return out;
}

double fraction_below(const std::vector<double>& values, double limit) {
  if (values.empty()) return 0;
  return double(std::count_if(values.begin(), values.end(), [&](double v) { return v < limit; })) /
         double(values.size());
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const std::size_t k = std::min(values.size() - 1, std::size_t(q * double(values.size())));
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}

double differing_fraction(const CellGrid& coarse, const CellGrid& fine, int factor) {
  if (fine.width != coarse.width * factor || fine.height != coarse.height * factor)
    throw std::invalid_argument("differing_fraction: the grids do not cover the same box");
  std::size_t differ = 0, solid = 0;
  for (int b = 0; b < coarse.height; ++b)
    for (int a = 0; a < coarse.width; ++a) {
      int count = 0;
      for (int y = 0; y < factor; ++y)
        for (int x = 0; x < factor; ++x)
          count +=
              fine.solid[std::size_t(b * factor + y) * std::size_t(fine.width) + std::size_t(a * factor + x)];
      const double f = double(count) / double(factor * factor);
      const int c = coarse.solid[std::size_t(b) * std::size_t(coarse.width) + std::size_t(a)];
      solid += std::size_t(c);
      differ += std::abs(f - c) > 0.5;
    }
  return solid > 0 ? double(differ) / double(solid) : 0;
}

DesignCells smoothed_on_finer_lattice(const DesignCells& cells, int refine) {
  const CellOutline outline = cell_outline(cells.i.data(), cells.j.data(), cells.i.size(), true);
  DesignCells out;
  out.spacing = cells.spacing / refine;
  out.thickness = cells.thickness;
  if (cells.i.empty()) return out;
  const auto [imin, imax] = std::minmax_element(cells.i.begin(), cells.i.end());
  const auto [jmin, jmax] = std::minmax_element(cells.j.begin(), cells.j.end());
  // In half cells of the coarse lattice, a fine cell centre (a, b) is at
  // ((2 a + 1) / refine, (2 b + 1) / refine): scanlines at those heights, crossings even-odd.
  std::vector<double> crossings;
  for (int b = *jmin * refine; b < (*jmax + 1) * refine; ++b) {
    const double y = double(2 * b + 1) / refine;
    crossings.clear();
    for (const OutlineLoop& loop : outline.loops)
      for (std::size_t k = 0; k < loop.points.size(); ++k) {
        const OutlinePoint& p = loop.points[k];
        const OutlinePoint& q = loop.points[(k + 1) % loop.points.size()];
        if ((double(p.y) <= y) == (double(q.y) <= y)) continue;
        crossings.push_back(double(p.x) + (y - double(p.y)) * double(q.x - p.x) / double(q.y - p.y));
      }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t c = 0; c + 1 < crossings.size(); c += 2)
      for (int a = *imin * refine; a < (*imax + 1) * refine; ++a) {
        const double x = double(2 * a + 1) / refine;
        if (x > crossings[c] && x < crossings[c + 1]) out.i.push_back(a), out.j.push_back(b);
      }
  }
  return out;
}

}  // namespace mpstopo::metrics
