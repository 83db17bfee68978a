// The closed surface of cells of the cubic lattice (engine/model/cell_surface.h): every edge of two
// triangles in opposite directions, outward normals, and the cells' volume, on blocks, random sets
// of cells and the configurations that are not manifold as cells (cells meeting along an edge only).
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include "engine/model/cell_surface.h"
#include "engine/model/smooth_surface.h"

using namespace mpstopo;

namespace {

struct Cells {
  std::vector<std::int32_t> i, j, k;
  void add(int a, int b, int c) { i.push_back(a), j.push_back(b), k.push_back(c); }
};

// What a mesh checker checks: each directed edge once, its reverse once (two triangles an edge, in
// opposite directions: a closed, consistently oriented surface), the normals those of the
// triangles' turning, and the enclosed volume by the divergence theorem.
struct Check {
  bool closed = true, normals = true;
  double volume = 0;
};
Check check(const CellSurface& s) {
  Check c;
  using Point = std::array<double, 3>;
  std::map<std::pair<Point, Point>, int> directed;
  for (const SurfaceTriangle& t : s.triangles) {
    for (int e = 0; e < 3; ++e) ++directed[{t.vertex[std::size_t(e)], t.vertex[std::size_t((e + 1) % 3)]}];
    const Point &a = t.vertex[0], &b = t.vertex[1], &d = t.vertex[2];
    const Point u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const Point n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int a2 = 0; a2 < 3; ++a2)
      if (std::abs(n[std::size_t(a2)] / length - t.normal[std::size_t(a2)]) > 1e-12) c.normals = false;
    c.volume += (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
                 a[2] * (b[0] * d[1] - b[1] * d[0])) /
                6;
  }
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) c.closed = false;
  }
  return c;
}

}  // namespace

TEST_CASE("cell surface: a block is closed, outward, and holds its cells' volume") {
  Cells cells;
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 5; ++a) cells.add(a, b, c);
  const double l0 = 0.002;
  const CellSurface s = cell_surface(cells.i, cells.j, cells.k, l0);
  CHECK(s.triangles.size() == 2 * 2 * (5 * 4 + 4 * 3 + 5 * 3));
  CHECK(s.split_edges == 0);
  const Check c = check(s);
  CHECK(c.closed);
  CHECK(c.normals);
  CHECK(c.volume == doctest::Approx(60 * l0 * l0 * l0).epsilon(1e-12));  // positive: the normals point out
}

TEST_CASE("cell surface: cells meeting along an edge or at a corner are split into manifold sheets") {
  const double l0 = 1;
  SUBCASE("two cells on one edge") {
    Cells cells;
    cells.add(0, 0, 0), cells.add(1, 1, 0);
    const CellSurface s = cell_surface(cells.i, cells.j, cells.k, l0);
    CHECK(s.split_edges == 1);
    const Check c = check(s);
    CHECK(c.closed);
    CHECK(c.normals);
    CHECK(c.volume < 2);
    CHECK(c.volume >= 2 - 0.5 * split_offset);
  }
  SUBCASE("an edge contact whose ends are joined through faces (a ring around the edge)") {
    // Around the edge x = y = 1, z in [1, 2]: cells (0, 0, 1) and (1, 1, 1) meet along it only, and
    // the layers below and above join them through faces.
    Cells cells;
    cells.add(0, 0, 1), cells.add(1, 1, 1);
    for (const int z : {0, 2}) cells.add(0, 0, z), cells.add(0, 1, z), cells.add(1, 1, z);
    const CellSurface s = cell_surface(cells.i, cells.j, cells.k, l0);
    CHECK(s.split_edges == 1);
    const Check c = check(s);
    CHECK(c.closed);
    CHECK(c.normals);
    CHECK(c.volume < 8);
    CHECK(c.volume >= 8 - 0.5 * split_offset);
  }
  SUBCASE("random sets of cells") {
    std::mt19937 rng(7);
    std::size_t split = 0;
    for (int trial = 0; trial < 20; ++trial) {
      Cells cells;
      std::bernoulli_distribution in(0.45);
      for (int c = 0; c < 5; ++c)
        for (int b = 0; b < 5; ++b)
          for (int a = 0; a < 5; ++a)
            if (in(rng)) cells.add(a, b, c);
      const CellSurface s = cell_surface(cells.i, cells.j, cells.k, l0);
      const Check c = check(s);
      CHECK(c.closed);
      CHECK(c.normals);
      // Each split edge takes at most split_offset l0^3 / 2 from the volume.
      CHECK(c.volume <= double(cells.i.size()) + 1e-9);
      CHECK(c.volume >= double(cells.i.size()) - 0.5 * split_offset * double(s.split_edges) - 1e-9);
      split += s.split_edges;
    }
    CHECK(split > 20);  // the sets do meet along edges
  }
}

TEST_CASE("cell surface: a cell listed twice is an error, not a surface") {
  Cells cells;
  cells.add(0, 0, 0), cells.add(0, 0, 0);
  CHECK_THROWS_AS(cell_surface(cells.i, cells.j, cells.k, 1.0), std::invalid_argument);
}

TEST_CASE(
    "smooth surface: closed, outward, the cells' volume, and a ball's area where the cells' is 1.5 times it") {
  // A ball of cells of radius 8 l0: the cells' surface has about 1.5 times the sphere's area
  // (each face is parallel to an axis); the smooth one should be close to the sphere's.
  Cells cells;
  const double r = 8;
  for (int c = -9; c < 9; ++c)
    for (int b = -9; b < 9; ++b)
      for (int a = -9; a < 9; ++a)
        if ((a + 0.5) * (a + 0.5) + (b + 0.5) * (b + 0.5) + (c + 0.5) * (c + 0.5) <= r * r)
          cells.add(a, b, c);
  const double l0 = 0.01;
  const SmoothSurface s = smooth_surface(cells.i, cells.j, cells.k, l0);
  const Check c = check(CellSurface{s.triangles, 0});
  CHECK(c.closed);
  CHECK(c.normals);
  const double volume = double(cells.i.size()) * l0 * l0 * l0;
  CHECK(c.volume == doctest::Approx(volume).epsilon(1e-3));
  CHECK(s.volume == doctest::Approx(c.volume).epsilon(1e-12));
  double area = 0, cells_area = 0;
  const auto triangle_area = [](const SurfaceTriangle& t) {
    const auto& a = t.vertex[0];
    const auto& b = t.vertex[1];
    const auto& d = t.vertex[2];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                 w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  };
  for (const SurfaceTriangle& t : s.triangles) area += triangle_area(t);
  for (const SurfaceTriangle& t : cell_surface(cells.i, cells.j, cells.k, l0).triangles)
    cells_area += triangle_area(t);
  // The sphere of the same volume.
  const double radius = std::cbrt(3 * volume / (4 * M_PI)), sphere = 4 * M_PI * radius * radius;
  MESSAGE("ball of " << cells.i.size() << " cells: smooth area / sphere " << area / sphere << ", cells' "
                     << cells_area / sphere << ", level " << s.level);
  CHECK(cells_area / sphere > 1.4);
  CHECK(std::abs(area / sphere - 1) < 0.03);
}

TEST_CASE("smooth surface: a design of thin members stays closed and keeps its volume") {
  std::mt19937 rng(3);
  std::bernoulli_distribution in(0.5);
  Cells cells;
  for (int c = 0; c < 6; ++c)
    for (int b = 0; b < 6; ++b)
      for (int a = 0; a < 6; ++a)
        if (in(rng)) cells.add(a, b, c);
  const SmoothSurface s = smooth_surface(cells.i, cells.j, cells.k, 1.0);
  const Check c = check(CellSurface{s.triangles, 0});
  CHECK(c.closed);
  CHECK(c.normals);
  CHECK(c.volume == doctest::Approx(double(cells.i.size())).epsilon(1e-3));
}
