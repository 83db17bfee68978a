#include "engine/model/force_operator.h"

#include "engine/model/simd_dispatch.h"

namespace mpstopo {

template <class Real, int Dimension>
ForceOperator<Real, Dimension>::ForceOperator(const Body<Real, Dimension>& body) : body_(body) {
  auto& c = static_cast<ForceColumns<Real, Dimension>&>(*this);
  if constexpr (Dimension == 3) {
    for (auto* column :
         {&c.ux, &c.uy, &c.uz, &c.tx, &c.ty, &c.tz, &c.fx, &c.fy, &c.fz, &c.mx, &c.my, &c.mz, &c.sigma_m})
      column->assign(body.size(), Real(0));
  } else {
    for (auto* column : {&c.ux, &c.uy, &c.theta, &c.fx, &c.fy, &c.torque, &c.sigma_m})
      column->assign(body.size(), Real(0));
  }
}

template <class Real, int Dimension>
void ForceOperator<Real, Dimension>::evaluate(Kinematics kinematics, KernelPath path) {
  const std::size_t n = body_.size();
  auto& c = static_cast<ForceColumns<Real, Dimension>&>(*this);
  const bool finite = kinematics == Kinematics::finite;
  if (finite && rotation_[0].size() != n)
    for (Column<Real>& r : rotation_) r.assign(n, Real(0));
  if constexpr (Dimension == 3) {
    kernels::StateView3<Real> state{c.ux.data(), c.uy.data(), c.uz.data(),
                                    c.tx.data(), c.ty.data(), c.tz.data()};
    if (finite) {
      const auto quaternions = kernel_table<Real>(path).quaternions;
      for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
        quaternions(c.tx.data(), c.ty.data(), c.tz.data(), begin, end, rotation_[0].data(),
                    rotation_[1].data(), rotation_[2].data(), rotation_[3].data());
      });
      state.qw = rotation_[0].data(), state.qx = rotation_[1].data();
      state.qy = rotation_[2].data(), state.qz = rotation_[3].data();
    }
    evaluate_forces(
        body_, kinematics, state,
        {c.sigma_m.data(), c.fx.data(), c.fy.data(), c.fz.data(), c.mx.data(), c.my.data(), c.mz.data()},
        path);
  } else {
    kernels::StateView<Real> state{c.ux.data(), c.uy.data(), c.theta.data(), nullptr, nullptr};
    if (finite) {
      evaluate_half_angles(n, c.theta.data(), rotation_[0].data(), rotation_[1].data(), path);
      state.half_sin = rotation_[0].data();
      state.half_vers = rotation_[1].data();
    }
    evaluate_forces(body_, kinematics, state, {c.sigma_m.data(), c.fx.data(), c.fy.data(), c.torque.data()},
                    path);
  }
}

template class ForceOperator<float, 2>;
template class ForceOperator<double, 2>;
template class ForceOperator<float, 3>;
template class ForceOperator<double, 3>;

}  // namespace mpstopo
