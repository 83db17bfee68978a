// Measures of a design's geometry, for comparing designs of one scene at different lattice
// spacings (tools/length_scale_study.cpp): its holes, the thickness of its members, and how much
// two designs differ once drawn on the same lattice.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/io/design_files.h"

namespace mpstopo::metrics {

// A design's cells on a grid over a box of its lattice: cell (i0 + a, j0 + b) is solid[b width + a].
struct CellGrid {
  int i0 = 0, j0 = 0, width = 0, height = 0;
  double spacing = 0;
  std::vector<char> solid;
};

// The cells of `cells` inside the box [x0, x0 + w] x [y0, y0 + h] (lengths, a multiple of the
// spacing).
CellGrid grid_of(const DesignCells& cells, double x0, double y0, double w, double h);

// Holes of the material: the loops of its outline that bound void inside it (engine/model/cell_outline.h).
std::size_t holes(const DesignCells& cells);

// The local thickness of the material, by area: for each point of the material, the diameter of
// the largest disk inside the material that covers it (Hildebrand and Rueegsegger's definition),
// measured on the grid refined `refine` times a side, outside the grid counted as void. Returns
// the thickness (length) of every solid subcell, or, given `counted` (a flag a cell of the grid,
// in the layout of `solid`), of those whose cell is counted: the material around is measured
// whole, and what is reported is that of the counted cells (the design domain's, not the supports').
std::vector<double> local_thickness(const CellGrid& grid, int refine = 2,
                                    const std::vector<char>* counted = nullptr);

// The fraction of the values below `limit`, and the value below which a fraction `q` lies.
double fraction_below(const std::vector<double>& values, double limit);
double quantile(std::vector<double> values, double q);

// The fine grid averaged onto the coarse one (`factor` fine cells a coarse side, the same box): a
// coarse cell is counted as different when the fine cells' solid fraction in it is more than a
// half away from its own (solid 1, void 0). Returns the different cells over the coarse solid ones.
double differing_fraction(const CellGrid& coarse, const CellGrid& fine, int factor);

// The cells of a lattice `refine` times finer whose centres lie inside the design's smoothed
// outline (engine/model/cell_outline.h: the staircase cut at the midpoints of its edges), the
// shape a user takes from `mpstopo export --smooth`.
DesignCells smoothed_on_finer_lattice(const DesignCells& cells, int refine);

}  // namespace mpstopo::metrics
