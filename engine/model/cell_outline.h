// The boundary of a set of lattice cells as closed polygons: what a drawing or CAD program
// needs of a design. Exact integer geometry, so that the polygons enclose the cells' area
// exactly and the tests can check it without tolerances.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mpstopo {

// A polygon vertex in half cells: the corner (i, j) of the lattice, at (i l0, j l0), is (2i, 2j).
// Half cells hold the smoothed outline's midpoints exactly.
struct OutlinePoint {
  std::int64_t x = 0, y = 0;
  bool operator==(const OutlinePoint&) const = default;
};

// A closed loop (the last point joins the first), material on its left: an outer boundary runs
// counter-clockwise, a hole's boundary clockwise. No two consecutive edges are collinear.
struct OutlineLoop {
  std::vector<OutlinePoint> points;
  bool hole = false;
};

struct CellOutline {
  std::vector<OutlineLoop> loops;
  std::size_t pieces() const;  // outer loops
  std::size_t holes() const;
};

// Twice the signed area of a loop, in (half cells)^2: l0^2 / 4 each; positive counter-clockwise.
std::int64_t twice_signed_area(const OutlineLoop& loop);

// The outline of the cells (i[k], j[k]), k < n (each cell once).
//
// Unsmoothed, the loops follow the cells' edges. Two cells that meet only at a corner are
// separate pieces (as they are for the design's connectivity): the loop turns left there, so a
// loop may touch another, or itself, at such a corner but never crosses.
//
// Smoothed, each loop joins the midpoints of its unit edges instead: each corner of the
// staircase is cut off by a triangle of an eighth of a cell's area (a convex corner loses
// it, a concave one gains it), so a staircase at 45 degrees becomes a straight line. A
// rectilinear loop has four more convex corners than concave ones (a hole four fewer), so the
// area changes by exactly (holes - pieces) / 2 cells, and since the cut triangles lie within
// half a cell of distinct corners, no two loops meet any more.
CellOutline cell_outline(const std::int32_t* i, const std::int32_t* j, std::size_t n, bool smooth);

}  // namespace mpstopo
