#include "engine/model/force_operator.h"

namespace mpstopo {

template <class Real>
ForceOperator<Real>::ForceOperator(const Body<Real>& body)
    : ux(body.size()),
      uy(body.size()),
      theta(body.size()),
      fx(body.size()),
      fy(body.size()),
      torque(body.size()),
      sigma_m(body.size()),
      body_(body) {}

template <class Real>
void ForceOperator<Real>::evaluate(Kinematics kinematics, KernelPath path) {
  const std::size_t n = body_.size();
  kernels::StateView<Real> state{ux.data(), uy.data(), theta.data(), nullptr, nullptr};
  if (kinematics == Kinematics::finite) {
    if (half_sin_.size() != n) half_sin_.resize(n), half_vers_.resize(n);
    evaluate_half_angles(n, theta.data(), half_sin_.data(), half_vers_.data(), path);
    state.half_sin = half_sin_.data();
    state.half_vers = half_vers_.data();
  }
  evaluate_forces(body_, kinematics, state, {sigma_m.data(), fx.data(), fy.data(), torque.data()}, path);
}

template class ForceOperator<float>;
template class ForceOperator<double>;

}  // namespace mpstopo
