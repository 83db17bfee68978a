#include "engine/solve/time_integration.h"

#include "engine/model/simd_dispatch.h"
#include "kernels/integrate_kernel.h"
#include "kernels/integrate_kernel_3d.h"

namespace mpstopo {

template <class Real, int Dimension>
void integrate_step(Body<Real, Dimension>& body, const StepSettings& step, Kinematics kinematics) {
  auto& p = body.particles;
  const kernels::IntegrateConstants<Real> c{Real(step.dt), Real(1 / body.mass()),
                                            Real(1 / body.spin_inertia()), Real(step.load_scale),
                                            Real(step.damping)};
  if constexpr (Dimension == 3) {
    const kernels::IntegrateView3<Real> view{
        p.ux.data(),     p.uy.data(),   p.uz.data(), p.tx.data(), p.ty.data(),     p.tz.data(),
        p.vx.data(),     p.vy.data(),   p.vz.data(), p.wx.data(), p.wy.data(),     p.wz.data(),
        p.qw.data(),     p.qx.data(),   p.qy.data(), p.qz.data(), p.fx.data(),     p.fy.data(),
        p.fz.data(),     p.mx.data(),   p.my.data(), p.mz.data(), p.load_x.data(), p.load_y.data(),
        p.load_z.data(), p.flags.data()};
    const auto integrate = kernel_table<Real>(step.kernel).integrate3[int(kinematics)];
    for_each_chunk(body.size(), [&](std::size_t b, std::size_t e) { integrate(view, c, b, e); });
  } else {
    const kernels::IntegrateView<Real> view{
        p.ux.data(), p.uy.data(), p.theta.data(),  p.vx.data(),     p.vy.data(),     p.omega.data(),
        p.fx.data(), p.fy.data(), p.torque.data(), p.load_x.data(), p.load_y.data(), p.flags.data()};
    const auto integrate = kernel_table<Real>(step.kernel).integrate;
    for_each_chunk(body.size(), [&](std::size_t b, std::size_t e) { integrate(view, c, b, e); });
  }
}

template <class Real>
void rotation_vectors_from_quaternions(Particles<Real, 3>& p) {
  for_each_chunk(p.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      kernels::rotation_vector_of<Real>({p.qw[q], p.qx[q], p.qy[q], p.qz[q]}, p.tx[q], p.ty[q], p.tz[q]);
  });
}

template void integrate_step(Body<float, 2>&, const StepSettings&, Kinematics);
template void integrate_step(Body<double, 2>&, const StepSettings&, Kinematics);
template void integrate_step(Body<float, 3>&, const StepSettings&, Kinematics);
template void integrate_step(Body<double, 3>&, const StepSettings&, Kinematics);
template void rotation_vectors_from_quaternions(Particles<float, 3>&);
template void rotation_vectors_from_quaternions(Particles<double, 3>&);

}  // namespace mpstopo
