// The optimality-criteria update of SIMP (Sigmund 2001), shared by the 2D and 3D references
// (tools/reference/simp.h): every designed element's density becomes
//   clamp(x_e sqrt(-dc_e / lambda), max(0, x_e - move), min(1, x_e + move)),
// passive elements stay solid, and the Lagrange multiplier lambda of the volume constraint is
// found by bisection so that the densities sum to the target volume.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace mpstopo::reference {

// x: the densities, updated in place; dc: the filtered sensitivities (negative); passive_solid:
// elements kept at 1 (empty: none). Returns the largest change of a density.
inline double optimality_criteria_update(std::vector<double>& x, const std::vector<double>& dc,
                                         const std::vector<char>& passive_solid, double target_volume,
                                         double move = 0.2) {
  const std::size_t ne = x.size();
  const auto passive = [&](std::size_t e) { return !passive_solid.empty() && passive_solid[e]; };
  double lo = 0, hi = 1e9;
  std::vector<double> next(ne);
  while ((hi - lo) / (hi + lo) > 1e-3) {
    const double mid = 0.5 * (lo + hi);
    double volume = 0;
    for (std::size_t e = 0; e < ne; ++e) {
      const double be = x[e] * std::sqrt(-dc[e] / mid);
      next[e] = passive(e) ? 1.0 : std::clamp(be, std::max(0.0, x[e] - move), std::min(1.0, x[e] + move));
      volume += next[e];
    }
    (volume > target_volume ? lo : hi) = mid;
  }
  double change = 0;
  for (std::size_t e = 0; e < ne; ++e) change = std::max(change, std::abs(next[e] - x[e]));
  x = next;
  return change;
}

}  // namespace mpstopo::reference
