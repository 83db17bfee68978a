// One step of symplectic Euler (15)-(16) for every particle of a body on the cubic lattice, under
// TBB, with the forces of the last evaluation (kernels/integrate_kernel_3d.h).
#pragma once

#include "engine/model/body_3d.h"
#include "engine/solve/time_integration.h"

namespace mpstopo {

// Finite kinematics turns the quaternions (the rotation of a dynamic run); small kinematics adds to
// the rotation vectors.
template <class Real>
void integrate_step(Body3<Real>& body, const StepSettings& step, Kinematics kinematics);

// The rotation vectors of the quaternions, angle in [0, pi], after a run that turned them.
template <class Real>
void rotation_vectors_from_quaternions(Particles3<Real>& particles);

}  // namespace mpstopo
