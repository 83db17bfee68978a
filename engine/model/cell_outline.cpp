#include "engine/model/cell_outline.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <unordered_map>

namespace mpstopo {
namespace {

// Directions of a unit edge, counter-clockwise: +x, +y, -x, -y. Turning left adds one.
constexpr std::array<int, 4> dx{1, 0, -1, 0}, dy{0, 1, 0, -1};

struct UnitEdge {
  std::int64_t x, y;  // start corner, cells
  int direction;
};

std::uint64_t corner_key(std::int64_t x, std::int64_t y) {
  return (std::uint64_t(std::uint32_t(std::int32_t(x))) << 32) | std::uint32_t(std::int32_t(y));
}

std::int64_t cross(const OutlinePoint& a, const OutlinePoint& b, const OutlinePoint& c) {
  return (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
}

// Drops the points where the loop goes straight on.
std::vector<OutlinePoint> without_collinear(const std::vector<OutlinePoint>& p) {
  std::vector<OutlinePoint> out;
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k)
    if (cross(p[(k + n - 1) % n], p[k], p[(k + 1) % n]) != 0) out.push_back(p[k]);
  return out;
}

}  // namespace

std::size_t CellOutline::pieces() const {
  return std::size_t(std::count_if(loops.begin(), loops.end(), [](const OutlineLoop& l) { return !l.hole; }));
}
std::size_t CellOutline::holes() const { return loops.size() - pieces(); }

std::int64_t twice_signed_area(const OutlineLoop& loop) {
  std::int64_t sum = 0;
  const std::size_t n = loop.points.size();
  for (std::size_t k = 0; k < n; ++k) {
    const OutlinePoint& a = loop.points[k];
    const OutlinePoint& b = loop.points[(k + 1) % n];
    sum += a.x * b.y - b.x * a.y;
  }
  return sum;
}

CellOutline cell_outline(const std::int32_t* ci, const std::int32_t* cj, std::size_t n, bool smooth) {
  CellOutline outline;
  if (n == 0) return outline;
  // Occupancy over the cells' bounding box with a margin of one empty cell.
  const auto [imin, imax] = std::minmax_element(ci, ci + n);
  const auto [jmin, jmax] = std::minmax_element(cj, cj + n);
  const std::int64_t i0 = std::int64_t(*imin) - 1, j0 = std::int64_t(*jmin) - 1;
  const std::int64_t w = std::int64_t(*imax) - i0 + 2, h = std::int64_t(*jmax) - j0 + 2;
  std::vector<std::uint8_t> filled(std::size_t(w * h), 0);
  const auto at = [&](std::int64_t i, std::int64_t j) -> std::uint8_t& {
    return filled[std::size_t((j - j0) * w + (i - i0))];
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (at(ci[k], cj[k])) throw std::invalid_argument("cell_outline: a cell given twice");
    at(ci[k], cj[k]) = 1;
  }

  // Every cell edge with material on one side only, directed with the material on its left; in
  // row-major order, so the loops come out in an order that does not depend on the input's.
  std::vector<UnitEdge> edges;
  for (std::int64_t j = j0 + 1; j < j0 + h - 1; ++j)
    for (std::int64_t i = i0 + 1; i < i0 + w - 1; ++i) {
      if (!at(i, j)) continue;
      if (!at(i, j - 1)) edges.push_back({i, j, 0});
      if (!at(i + 1, j)) edges.push_back({i + 1, j, 1});
      if (!at(i, j + 1)) edges.push_back({i + 1, j + 1, 2});
      if (!at(i - 1, j)) edges.push_back({i, j + 1, 3});
    }
  // The edges leaving each corner: one, or two where cells meet only at the corner.
  std::unordered_map<std::uint64_t, std::array<std::int64_t, 2>> leaving;
  leaving.reserve(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    auto [it, inserted] =
        leaving.try_emplace(corner_key(edges[e].x, edges[e].y), std::array<std::int64_t, 2>{-1, -1});
    it->second[it->second[0] < 0 ? 0 : 1] = std::int64_t(e);
  }

  std::vector<bool> used(edges.size(), false);
  for (std::size_t first = 0; first < edges.size(); ++first) {
    if (used[first]) continue;
    std::vector<OutlinePoint> points;
    std::size_t e = first;
    while (!used[e]) {
      used[e] = true;
      const UnitEdge& u = edges[e];
      points.push_back(smooth ? OutlinePoint{2 * u.x + dx[u.direction], 2 * u.y + dy[u.direction]}
                              : OutlinePoint{2 * u.x, 2 * u.y});
      const std::array<std::int64_t, 2>& next =
          leaving.at(corner_key(u.x + dx[u.direction], u.y + dy[u.direction]));
      // Where two edges leave, the left turn keeps to the cell just passed (the two cells that
      // meet at the corner stay apart); the other is the right turn. The left turn pairs each
      // edge arriving at a corner with one leaving it, so the walk closes at its first edge.
      std::size_t pick = std::size_t(next[0]);
      if (next[1] >= 0 && edges[std::size_t(next[1])].direction == (u.direction + 1) % 4)
        pick = std::size_t(next[1]);
      e = pick;
    }
    OutlineLoop loop;
    loop.points = without_collinear(points);
    loop.hole = twice_signed_area(loop) < 0;
    outline.loops.push_back(std::move(loop));
  }
  return outline;
}

}  // namespace mpstopo
