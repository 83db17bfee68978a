// A region of the plane made of shapes (boxes, circles, polygons) added and cut away, and of
// lattice cells given one by one (from a picture): the domain a body fills, the material an
// optimiser keeps (frozen), the void it never grows into.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "engine/model/box.h"

namespace mpstopo {

struct Circle {
  double x = 0, y = 0, radius = 0;  // m
};

// A simple polygon (its edges do not cross), in either orientation; the last vertex joins the first.
struct Polygon {
  std::vector<std::array<double, 2>> points;  // m
};

using Shape = std::variant<Box<2>, Circle, Polygon>;

// Whether (x, y) lies in the shape, its boundary widened by `tolerance` (m), as Box<2>::contains.
bool shape_contains(const Shape& shape, double x, double y, double tolerance);
Box<2> shape_bounds(const Shape& shape);

// A lattice cell (i, j), ordered row-major.
struct CellIndex {
  std::int32_t i = 0, j = 0;
  bool operator==(const CellIndex&) const = default;
  bool operator<(const CellIndex& o) const { return j != o.j ? j < o.j : i < o.i; }
};

struct Region {
  Region() = default;
  // A union of boxes, the most common region: Region{{xmin, ymin, xmax, ymax}, ...}.
  Region(std::initializer_list<Box<2>> boxes) : shapes(boxes.begin(), boxes.end()) {}

  std::vector<Shape> shapes;     // their union
  std::vector<CellIndex> cells;  // added to it, one by one
  std::vector<Shape> cut;        // taken away from both

  bool empty() const { return shapes.empty() && cells.empty(); }
  // Whether cell (i, j), centred at (x, y), lies in the region (a cell centre on a shape's
  // boundary lies in it, as Box<2>::contains decides). `cells` must be sorted (normalise()).
  bool contains_cell(std::int32_t i, std::int32_t j, double x, double y, double tolerance) const;
  // Sorts `cells` and removes repeats.
  void normalise();
  // A box around each shape and one around the cells at `spacing`: what the lattice extent of
  // the region is found from.
  std::vector<Box<2>> bounds(double spacing) const;
};

// The cells from lo to hi (inclusive) along both axes: the part of a lattice one rank of a
// distributed solve holds.
struct CellClip {
  CellIndex lo, hi;
  bool contains(const CellIndex& c) const { return c.i >= lo.i && c.i <= hi.i && c.j >= lo.j && c.j <= hi.j; }
};

// The cells a region covers at a spacing, row-major, each once; with a clip, those of them inside
// it (found without visiting the rest). The caller has checked the region's extent
// (lattice_extent of bounds()).
std::vector<CellIndex> region_cells(const Region& region, double spacing,
                                    const std::optional<CellClip>& clip = std::nullopt);

}  // namespace mpstopo
