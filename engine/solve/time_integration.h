// One step of symplectic Euler (15)-(16) for every particle of a body of either lattice, under
// TBB, with the forces of the last evaluation (kernels/integrate_kernel.h,
// kernels/integrate_kernel_3d.h).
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

// On the cubic lattice finite kinematics turns the quaternions (the rotation of a dynamic run)
// and small kinematics adds to the rotation vectors; on the square lattice the rotation is an
// angle, which adds under either.
template <class Real, int Dimension>
void integrate_step(Body<Real, Dimension>& body, const StepSettings& step, Kinematics kinematics);

// The rotation vectors of the quaternions, angle in [0, pi], after a run that turned them.
template <class Real>
void rotation_vectors_from_quaternions(Particles<Real, 3>& particles);

}  // namespace mpstopo
