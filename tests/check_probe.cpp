// A wrong call that MPSTOPO_ASSERT must stop (built only where the checks are on): forces of a
// body whose bonds were never built. Its CTest test passes when the check's message is printed.
#include "engine/model/force_evaluator.h"
#include "tests/test_support.h"

int main() {
  mpstopo::Body<double, 2> body(mpstopo::test::steel_like(), 0.01, 2.0,
                                mpstopo::SurfaceCorrection::directional);
  body.fill({{0.0, 0.0, 0.1, 0.05}});  // no rebuild_bonds()
  mpstopo::evaluate_forces(body, mpstopo::Kinematics::small);
  return 0;  // not reached when the check is on
}
