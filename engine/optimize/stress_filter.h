// The length scale of a design (docs/MODEL.md section 4, "Filter"): the stresses the rule ranks
// averaged over a radius R in the scene's length unit, so that what the rule sees of a member
// depends on its size in metres, not in cells.
//
// The filtered stress of domain cell c is the weighted mean over the domain's cells d,
//
//   s~(c) = sum_d w(|x_c - x_d|) s(d) / sum_d w(|x_c - x_d|),   w(r) = exp(-10 r^2 / (3 R^2)),
//
// with s(d) the stress of the particle in cell d and 0 in an empty cell: a member thinner than
// about R shares its weights with the empty cells beside it and looks less stressed than a thick
// one at the same stress, as in BESO's sensitivity filter and SIMP's density filter, and an
// empty cell next to stressed material gets a stress of its own (the births' priority). Cells
// outside the domain carry no weight, so its edges are not seen as holes. The Gaussian has the
// second moment of the cone max(0, R - r) those filters use (3 R^2 / 10), so a radius is as
// wide in either; it is separable, so the cost a cell grows as R / l0, not (R / l0)^2, and it is
// cut where it falls below 6e-4 (|dx| or |dy| > 1.5 R). On the cubic lattice the same with a
// pass along z. Each sum runs in a fixed order: the field does not depend on the number of threads.
#pragma once

#include <vector>

#include "engine/model/body.h"
#include "engine/optimize/design_domain.h"

namespace mpstopo {

class StressFilter {
 public:
  // The smallest radius that is a filter, in cells: below it the weights of the neighbours are
  // under a quarter of the cell's own.
  static constexpr double minimum_radius_cells = 1.5;

  StressFilter() = default;  // no filter
  // radius: R in the scene's length unit; 0, or less than minimum_radius_cells l0, is no filter.
  StressFilter(const DesignDomain& domain, double spacing, double radius);

  bool active() const { return taps_.size() > 1; }
  double radius() const { return radius_; }
  const CellField& weight_sum() const { return weight_sum_; }
  // The filtered stress of every domain cell, from `stress` per particle of the body (a Body of either
  // lattice).
  template <class B>
  CellField smooth(const B& body, const std::vector<double>& stress) const;

 private:
  // One separable pass of the weights over a field of the box's size, along axis 0, 1 or 2.
  void convolve(const std::vector<double>& in, std::vector<double>& out, int axis) const;
  // The passes along every axis of the lattice, in place.
  void convolve_all(std::vector<double>& field) const;

  double radius_ = 0;
  std::vector<double> taps_;  // w at 0, 1, ..., T cells along one axis
  CellField weight_sum_;      // sum_d w over the domain's cells: the denominator, fixed
  std::vector<char> in_domain_;
};

}  // namespace mpstopo
