// The 3D cantilever of the SIMP comparison, at any size: a block of nx x ny x nz cells (l0 = 1 cm) held at
// its back face and loaded down along the lower edge of its free end, designed to a volume fraction by
// mpstopo (small kinematics) and by the 3D SIMP reference (tools/reference/simp.h) with the same filter
// radius in cells, both 0/1 designs judged by CalculiX C3D20R bricks on their cells, held and loaded alike.
// The test (tests/test_design_quality_3d.cpp) runs 24 x 12 x 12; the study program
// (tools/cantilever_3d_study.cpp) any size, timing each method.
#pragma once

#include <cstddef>

#include "engine/optimize/ca_eso_rule.h"

namespace mpstopo::study {

struct Cantilever3dComparison {
  std::size_t cells = 0, simp_cells = 0;       // of the two 0/1 designs
  double compliance = 0, simp_compliance = 0;  // J, by CalculiX
  double ratio = 0;                            // volume-normalised: mpstopo's over SIMP's
  std::size_t stages = 0;                      // mpstopo's
  int simp_iterations = 0;
  double seconds = 0, simp_seconds = 0;  // each method's design, wall clock
  double calculix_seconds = 0;           // the two CalculiX solves
};

// Without `with_simp`, mpstopo's design only (the SIMP members stay zero, the ratio too). `rule`:
// mpstopo's rule but its target and filter radius, which the two arguments set.
Cantilever3dComparison compare_cantilever_3d(int nx, int ny, int nz, double volume_fraction,
                                             double filter_cells, bool with_simp = true,
                                             const RuleSettings& rule = {});

}  // namespace mpstopo::study
