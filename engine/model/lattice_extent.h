// How many lattice cells a set of boxes covers at a spacing, found in floating point before any
// cell index is converted to an integer or any column allocated: a spacing of 1e-12 m or a box
// far from the origin is then a clear refusal instead of an integer overflow or a failed
// allocation.
#pragma once

#include <vector>

#include "engine/model/box.h"

namespace mpstopo {

struct LatticeExtent {
  // False if a cell index of a box lies outside +-2^30 (room for the lattice index's margin
  // and the stencil's offsets inside a 32-bit integer) or is not finite.
  bool indices_fit = true;
  double cells = 0;           // cell centres inside the boxes (overlaps counted twice)
  double bounding_cells = 0;  // cells of the boxes' bounding box: the lattice index's size

  // Whether a body of these cells fits the 32-bit particle indices and the lattice index.
  bool indexable() const { return indices_fit && cells <= 2e9 && bounding_cells <= 4e9; }
};

LatticeExtent lattice_extent(const std::vector<Box<2>>& boxes, double spacing);

// The first and last cell index whose centre (k + 1/2) l0 lies in [lo, hi] (with the same
// tolerance Body::fill uses), as doubles.
struct CellRange {
  double first, last;
};
CellRange cell_range(double lo, double hi, double spacing);

}  // namespace mpstopo
