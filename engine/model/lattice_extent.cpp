#include "engine/model/lattice_extent.h"

#include <algorithm>
#include <cmath>

namespace mpstopo {

CellRange cell_range(double lo, double hi, double spacing) {
  const double tol = 1e-9 * spacing;
  return {std::ceil((lo - tol) / spacing - 0.5), std::floor((hi + tol) / spacing - 0.5)};
}

LatticeExtent lattice_extent(const std::vector<Box<2>>& boxes, double spacing) {
  constexpr double limit = 1073741824.0;  // 2^30
  LatticeExtent e;
  if (boxes.empty()) return e;
  double imin = HUGE_VAL, imax = -HUGE_VAL, jmin = HUGE_VAL, jmax = -HUGE_VAL;
  for (const Box<2>& b : boxes) {
    const CellRange x = cell_range(b.xmin, b.xmax, spacing), y = cell_range(b.ymin, b.ymax, spacing);
    for (const double k : {x.first, x.last, y.first, y.last})
      if (!(std::abs(k) < limit)) e.indices_fit = false;
    if (x.last < x.first || y.last < y.first) continue;
    e.cells += (x.last - x.first + 1) * (y.last - y.first + 1);
    imin = std::min(imin, x.first), imax = std::max(imax, x.last);
    jmin = std::min(jmin, y.first), jmax = std::max(jmax, y.last);
  }
  if (e.cells > 0) e.bounding_cells = (imax - imin + 1) * (jmax - jmin + 1);
  return e;
}

}  // namespace mpstopo
