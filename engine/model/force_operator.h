// Forces of states other than the body's own, in work columns of its own, on either lattice.
//
// The solvers' products and probes (Krylov products K v, Jacobian-vector products by central
// differences, the probes of the preconditioners, the power iteration of the highest frequency)
// evaluate the force kernel on states that are not the body's. A ForceOperator holds the state
// to evaluate and the results, so that the body is only read: a solve leaves it as it was,
// without saving and restoring it. Seven columns of the body's precision (thirteen on the cubic
// lattice), and for finite kinematics the rotation's own (the half angles, or the quaternions),
// allocated on its first evaluation.
#pragma once

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"

namespace mpstopo {

// The state to evaluate, per particle of the body (displacement and rotation), and what an
// evaluation leaves: internal force, torque and hydrostatic stress of that state.
template <class Real, int Dimension>
struct ForceColumns;
template <class Real>
struct ForceColumns<Real, 2> {
  Column<Real> ux, uy, theta;
  Column<Real> fx, fy, torque, sigma_m;
};
template <class Real>
struct ForceColumns<Real, 3> {
  Column<Real> ux, uy, uz, tx, ty, tz;
  Column<Real> fx, fy, fz, mx, my, mz, sigma_m;
};

template <class Real, int Dimension>
class ForceOperator : public ForceColumns<Real, Dimension> {
 public:
  explicit ForceOperator(const Body<Real, Dimension>& body);

  // The two passes of docs/MODEL.md section 2 on the state columns with the body's bonds.
  void evaluate(Kinematics kinematics, KernelPath path = KernelPath::simd);

  const Body<Real, Dimension>& body() const { return body_; }

 private:
  const Body<Real, Dimension>& body_;
  // Finite kinematics only: sin(theta/2) and 1 - cos(theta/2), or the unit quaternion.
  Column<Real> rotation_[Dimension == 3 ? 4 : 2];
};

extern template class ForceOperator<float, 2>;
extern template class ForceOperator<double, 2>;
extern template class ForceOperator<float, 3>;
extern template class ForceOperator<double, 3>;

}  // namespace mpstopo
