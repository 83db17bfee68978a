// One force evaluation of a body on the cubic lattice: the two passes of docs/MODEL.md section 2 in
// 3D, run by TBB over the fixed chunks of engine/model/force_evaluator.h, the kinematics and the
// kernel chosen once per call.
#pragma once

#include "engine/model/body_3d.h"
#include "engine/model/force_evaluator.h"

namespace mpstopo {

// The quaternion of every particle's rotation vector (tx, ty, tz) into (qw, qx, qy, qz), under TBB.
template <class Real>
void evaluate_quaternions(Particles3<Real>& particles, KernelPath path = KernelPath::simd);

// Internal force, torque and hydrostatic stress of every particle from the current state. For
// finite kinematics the quaternions are the rotation: fill them first (evaluate_quaternions for a
// static state; a dynamic run integrates them).
template <class Real>
void evaluate_forces(Body3<Real>& body, Kinematics kinematics, KernelPath path = KernelPath::simd);

// The same passes for any state over the body's particles into any columns.
template <class Real>
void evaluate_forces(const Body3<Real>& body, Kinematics kinematics, const kernels::StateView3<Real>& state,
                     const kernels::ForceView3<Real>& out, KernelPath path = KernelPath::simd);

// Von Mises stress of every particle (docs/MODEL.md section 4 in 3D) from the current state.
template <class Real>
void evaluate_von_mises(Body3<Real>& body, Kinematics kinematics, KernelPath path = KernelPath::simd);

// The columns a body's own evaluation writes.
template <class Real>
kernels::ForceView3<Real> force_view(Particles3<Real>& p) {
  return {p.sigma_m.data(), p.fx.data(), p.fy.data(), p.fz.data(), p.mx.data(), p.my.data(), p.mz.data()};
}

}  // namespace mpstopo
