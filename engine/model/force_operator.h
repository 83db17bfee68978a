// Forces of states other than the body's own, in work columns of its own.
//
// The solvers' products and probes (Krylov products K v, Jacobian-vector products by central
// differences, the probes of the preconditioners, the power iteration of the highest frequency)
// evaluate the force kernel on states that are not the body's. A ForceOperator holds the state
// to evaluate and the results, so that the body is only read: a solve leaves it as it was,
// without saving and restoring it. Seven columns of the body's precision, and two more for finite
// kinematics (the half angles, allocated on its first evaluation).
#pragma once

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"

namespace mpstopo {

template <class Real>
class ForceOperator {
 public:
  explicit ForceOperator(const Body<Real>& body);

  // The state to evaluate, per particle of the body: displacement and rotation.
  Column<Real> ux, uy, theta;
  // What evaluate() leaves: internal force, torque and hydrostatic stress of that state.
  Column<Real> fx, fy, torque, sigma_m;

  // The two passes of docs/MODEL.md section 2 on (ux, uy, theta) with the body's bonds.
  void evaluate(Kinematics kinematics, KernelPath path = KernelPath::simd);

  const Body<Real>& body() const { return body_; }

 private:
  const Body<Real>& body_;
  Column<Real> half_sin_, half_vers_;  // finite kinematics only
};

extern template class ForceOperator<float>;
extern template class ForceOperator<double>;

}  // namespace mpstopo
