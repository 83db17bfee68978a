#include "engine/solve/time_integration.h"

#include "engine/model/simd_dispatch.h"
#include "kernels/integrate_kernel.h"

namespace mpstopo {

template <class Real>
void integrate_step(Body<Real>& body, const StepSettings& step) {
  auto& p = body.particles;
  const kernels::IntegrateView<Real> view{p.ux.data(),     p.uy.data(),     p.theta.data(),  p.vx.data(),
                                          p.vy.data(),     p.omega.data(),  p.fx.data(),     p.fy.data(),
                                          p.torque.data(), p.load_x.data(), p.load_y.data(), p.flags.data()};
  const kernels::IntegrateConstants<Real> c{Real(step.dt), Real(1 / body.mass()),
                                            Real(1 / body.spin_inertia()), Real(step.load_scale),
                                            Real(step.damping)};
  const auto integrate = kernel_table<Real>(step.kernel).integrate;
  for_each_chunk(body.size(), [&](std::size_t b, std::size_t e) { integrate(view, c, b, e); });
}

template void integrate_step(Body<float>&, const StepSettings&);
template void integrate_step(Body<double>&, const StepSettings&);

}  // namespace mpstopo
