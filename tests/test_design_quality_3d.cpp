// The quality of a 3D design, judged by elements no one here wrote: a cantilever of 24 x 12 x 12
// cells at mass ratio 0.3, mpstopo's design against the 3D SIMP reference's 0/1 design at the same
// volume (tools/reference/simp.h), both as CalculiX C3D20R bricks on their cells, held and
// loaded alike (tools/cantilever_3d_comparison.h; tools/cantilever_3d_study runs other sizes).
#include <doctest/doctest.h>

#include "tools/calculix/calculix_model.h"
#include "tools/cantilever_3d_comparison.h"

using namespace mpstopo;

TEST_CASE("3D design quality: a 24 x 12 x 12 cantilever within 5 % of SIMP's by CalculiX" *
          doctest::test_suite("slow") * doctest::timeout(600)) {
  REQUIRE_MESSAGE(calculix::available(), "CalculiX (ccx) is needed: run tools/setup.sh");
  const study::Cantilever3dComparison c = study::compare_cantilever_3d(24, 12, 12, 0.3, 1.5);
  MESSAGE("3D cantilever 24 x 12 x 12, mass 0.3: mpstopo "
          << c.cells << " cells, CalculiX compliance " << c.compliance << " J (" << c.stages
          << " stages); SIMP " << c.simp_cells << " cells, " << c.simp_compliance << " J ("
          << c.simp_iterations << " iterations); ratio " << c.ratio);
  // The bound: mpstopo's volume-normalised compliance within 5 % of SIMP's 0/1 design
  // (measured: 3.5 % above it, 38 stages against 69 iterations; at 48 x 24 x 24, the size,
  // README "Designs in 3D").
  CHECK(c.ratio < 1.05);
}
