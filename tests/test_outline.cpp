// The design's outline (engine/model/cell_outline.h) against what the cells say independently:
// the area, a point-in-polygon test at every cell centre, the pieces and holes counted by flood
// fill, and an exhaustive search for crossing edges.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "engine/model/cell_outline.h"

namespace {

using mpstopo::CellOutline;
using mpstopo::OutlineLoop;
using mpstopo::OutlinePoint;

struct Grid {
  int w, h;
  std::vector<std::uint8_t> filled;  // row-major, w x h
  bool at(int i, int j) const { return i >= 0 && j >= 0 && i < w && j < h && filled[std::size_t(j * w + i)]; }
};

CellOutline outline_of(const Grid& g, bool smooth) {
  std::vector<std::int32_t> i, j;
  for (int y = 0; y < g.h; ++y)
    for (int x = 0; x < g.w; ++x)
      if (g.at(x, y)) i.push_back(x), j.push_back(y);
  return mpstopo::cell_outline(i.data(), j.data(), i.size(), smooth);
}

// Components by flood fill: of the cells through shared faces (a piece each), and of the empty
// cells through faces or corners, not counting the one outside (a hole each). Two pieces that
// meet at a corner leave the empty cells on either side of the corner joined.
std::pair<int, int> pieces_and_holes(const Grid& g) {
  const int W = g.w + 2, H = g.h + 2;  // with a margin of empty cells
  std::vector<int> label(std::size_t(W * H), -1);
  const auto full = [&](int x, int y) { return g.at(x - 1, y - 1); };
  int pieces = 0, empties = 0;
  for (int y0 = 0; y0 < H; ++y0)
    for (int x0 = 0; x0 < W; ++x0) {
      if (label[std::size_t(y0 * W + x0)] >= 0) continue;
      const bool material = full(x0, y0);
      (material ? pieces : empties)++;
      std::vector<std::pair<int, int>> stack{{x0, y0}};
      label[std::size_t(y0 * W + x0)] = 1;
      while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if ((dx == 0 && dy == 0) || (material && dx != 0 && dy != 0)) continue;
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= W || ny >= H || label[std::size_t(ny * W + nx)] >= 0) continue;
            if (full(nx, ny) != material) continue;
            label[std::size_t(ny * W + nx)] = 1;
            stack.push_back({nx, ny});
          }
      }
    }
  return {pieces, empties - 1};
}

// Even-odd rule at (px, py), a point on no edge.
bool inside(const CellOutline& o, double px, double py) {
  bool in = false;
  for (const OutlineLoop& loop : o.loops) {
    const std::size_t n = loop.points.size();
    for (std::size_t k = 0; k < n; ++k) {
      const OutlinePoint a = loop.points[k], b = loop.points[(k + 1) % n];
      if ((a.y > py) != (b.y > py) && px < a.x + (py - a.y) * double(b.x - a.x) / double(b.y - a.y)) in = !in;
    }
  }
  return in;
}

std::int64_t orientation(OutlinePoint a, OutlinePoint b, OutlinePoint c) {
  const std::int64_t v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  return (v > 0) - (v < 0);
}
bool on_segment(OutlinePoint a, OutlinePoint b, OutlinePoint p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
bool intersect(OutlinePoint a, OutlinePoint b, OutlinePoint c, OutlinePoint d) {
  const auto o1 = orientation(a, b, c), o2 = orientation(a, b, d), o3 = orientation(c, d, a),
             o4 = orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

struct Meetings {
  int crossings = 0;  // edges that cross or overlap
  int touches = 0;    // edges that share only a vertex, where they are not consecutive
};
Meetings meetings(const CellOutline& o) {
  struct Edge {
    OutlinePoint a, b;
    std::size_t loop, k, n;
  };
  std::vector<Edge> edges;
  for (std::size_t l = 0; l < o.loops.size(); ++l) {
    const auto& p = o.loops[l].points;
    for (std::size_t k = 0; k < p.size(); ++k) edges.push_back({p[k], p[(k + 1) % p.size()], l, k, p.size()});
  }
  Meetings m;
  for (std::size_t e = 0; e < edges.size(); ++e)
    for (std::size_t f = e + 1; f < edges.size(); ++f) {
      const Edge &x = edges[e], &y = edges[f];
      const bool consecutive = x.loop == y.loop && ((x.k + 1) % x.n == y.k || (y.k + 1) % y.n == x.k);
      if (!intersect(x.a, x.b, y.a, y.b)) continue;
      const int shared = (x.a == y.a) + (x.a == y.b) + (x.b == y.a) + (x.b == y.b);
      // Two edges that meet only at an end: consecutive ones must, others only touch. Anything
      // more (a crossing, an overlap, an end on the other's inside) is a crossing.
      const OutlinePoint common = (x.a == y.a || x.a == y.b) ? x.a : x.b;
      const OutlinePoint x_far = common == x.a ? x.b : x.a, y_far = common == y.a ? y.b : y.a;
      // Collinear edges from a common end overlap when they leave it on the same side.
      const bool overlap =
          orientation(x.a, x.b, y_far) == 0 &&
          (x_far.x - common.x) * (y_far.x - common.x) + (x_far.y - common.y) * (y_far.y - common.y) > 0;
      const bool only_an_end =
          shared == 1 && !overlap && !on_segment(x.a, x.b, y_far) && !on_segment(y.a, y.b, x_far);
      if (consecutive && only_an_end) continue;
      if (only_an_end) {
        ++m.touches;
        continue;
      }
      ++m.crossings;
    }
  return m;
}

void check_outline(const Grid& g) {
  std::int64_t cells = 0;
  for (const auto f : g.filled) cells += f;
  const auto [pieces, holes] = pieces_and_holes(g);
  for (const bool smooth : {false, true}) {
    CAPTURE(smooth);
    const CellOutline o = outline_of(g, smooth);
    CHECK(o.pieces() == std::size_t(pieces));
    CHECK(o.holes() == std::size_t(holes));
    std::int64_t twice_area = 0;
    for (const OutlineLoop& loop : o.loops) {
      REQUIRE(loop.points.size() >= (smooth ? 4u : 4u));
      twice_area += mpstopo::twice_signed_area(loop);
      CHECK((mpstopo::twice_signed_area(loop) < 0) == loop.hole);
    }
    // A cell is 4 square half cells. Smoothing cuts an eighth of a cell off each convex corner and
    // adds one at each concave corner: (holes - pieces) / 2 cells in all.
    CHECK(twice_area == 8 * cells + (smooth ? 4 * (std::int64_t(holes) - pieces) : 0));
    if (!smooth) {
      // Each cell centre is inside exactly when the cell is material.
      int wrong = 0;
      for (int y = -1; y <= g.h; ++y)
        for (int x = -1; x <= g.w; ++x) wrong += inside(o, 2 * x + 1, 2 * y + 1) != g.at(x, y);
      CHECK(wrong == 0);
    }
    const Meetings m = meetings(o);
    CHECK(m.crossings == 0);
    if (smooth) CHECK(m.touches == 0);  // the cut corners leave no two loops meeting
  }
}

}  // namespace

TEST_CASE("the outline of a single cell is its square") {
  const Grid g{1, 1, {1}};
  const CellOutline o = outline_of(g, false);
  REQUIRE(o.loops.size() == 1);
  CHECK(o.loops[0].points == std::vector<OutlinePoint>{{0, 0}, {2, 0}, {2, 2}, {0, 2}});
  const CellOutline s = outline_of(g, true);
  REQUIRE(s.loops.size() == 1);
  CHECK(s.loops[0].points == std::vector<OutlinePoint>{{1, 0}, {2, 1}, {1, 2}, {0, 1}});  // a diamond
  check_outline(g);
}

TEST_CASE("the outline of a ring has an inner loop, and two cells meeting at a corner are two pieces") {
  check_outline({3, 3, {1, 1, 1, 1, 0, 1, 1, 1, 1}});
  const Grid diagonal{2, 2, {1, 0, 0, 1}};
  const CellOutline o = outline_of(diagonal, false);
  CHECK(o.pieces() == 2);
  CHECK(meetings(o).touches == 4);  // each square's two edges at the shared corner, with the other's two
  check_outline(diagonal);
  check_outline({2, 2, {0, 1, 1, 0}});
  // A staircase at 45 degrees: smoothed, its stepped side is one straight edge.
  const Grid stairs{4, 4, {1, 1, 1, 1, 1, 1, 1, 0, 1, 1, 0, 0, 1, 0, 0, 0}};
  check_outline(stairs);
  CHECK(outline_of(stairs, true).loops[0].points ==
        std::vector<OutlinePoint>{{1, 0}, {7, 0}, {8, 1}, {1, 8}, {0, 7}, {0, 1}});
}

TEST_CASE("the outline of random cell sets encloses their area and nothing crosses") {
  std::mt19937 rng(20261215);
  for (const double fill : {0.3, 0.5, 0.7, 0.9}) {
    for (int trial = 0; trial < 3; ++trial) {
      Grid g{37, 23, {}};
      std::bernoulli_distribution cell(fill);
      for (int k = 0; k < g.w * g.h; ++k) g.filled.push_back(cell(rng));
      CAPTURE(fill);
      CAPTURE(trial);
      check_outline(g);
    }
  }
}
