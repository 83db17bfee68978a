// One step of symplectic Euler (15)-(16) for every particle of a body, under TBB, with the
// forces of the last evaluation.
#pragma once

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"

namespace mpstopo {

struct StepSettings {
  double dt = 0;
  double damping = 0;     // viscous damping coefficient c, 1/s
  double load_scale = 1;  // multiplies the external loads
  KernelPath kernel = KernelPath::simd;
};

template <class Real>
void integrate_step(Body<Real>& body, const StepSettings& step);

}  // namespace mpstopo
