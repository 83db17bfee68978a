#include "engine/model/force_evaluator.h"

#include "engine/model/checks.h"
#include "engine/model/simd_dispatch.h"

namespace mpstopo {
namespace {

template <class Real>
void run_passes(const Body<Real>& body, Kinematics kinematics, const SimdKernels<Real>& k,
                const kernels::StateView<Real>& state, const kernels::ForceView<Real>& out) {
  MPSTOPO_ASSERT(body.bonds.stride == body.size(),
                 "the bond table is of another particle count: call rebuild_bonds() after fill() or after "
                 "changing the particles");
  const std::size_t n = body.size();
  const int kin = int(kinematics);
  const auto bonds = body.bond_view();
  for_each_chunk(n,
                 [&](std::size_t b, std::size_t e) { k.hydrostatic[kin](state, bonds, b, e, out.sigma_m); });
  for_each_chunk(n, [&](std::size_t b, std::size_t e) {
    k.force[kin](state, bonds, out.sigma_m, b, e, out.fx, out.fy, out.torque);
  });
}

}  // namespace

template <class Real>
void evaluate_forces(Body<Real>& body, Kinematics kinematics, KernelPath path) {
  auto& p = body.particles;
  if (kinematics == Kinematics::finite)
    evaluate_half_angles(body.size(), p.theta.data(), p.half_sin.data(), p.half_vers.data(), path);
  run_passes(body, kinematics, kernel_table<Real>(path), body.state_view(),
             {p.sigma_m.data(), p.fx.data(), p.fy.data(), p.torque.data()});
}

template <class Real>
void evaluate_forces(const Body<Real>& body, Kinematics kinematics, const kernels::StateView<Real>& state,
                     const kernels::ForceView<Real>& out, KernelPath path) {
  run_passes(body, kinematics, kernel_table<Real>(path), state, out);
}

template <class Real>
void evaluate_half_angles(std::size_t n, const Real* theta, Real* half_sin, Real* half_vers,
                          KernelPath path) {
  const auto f = kernel_table<Real>(path).half_angles;
  for_each_chunk(n, [&](std::size_t b, std::size_t e) { f(theta, b, e, half_sin, half_vers); });
}

template <class Real>
void evaluate_von_mises(Body<Real>& body, Kinematics kinematics, BondVonMises form) {
  auto& p = body.particles;
  if (kinematics == Kinematics::finite)
    evaluate_half_angles(body.size(), p.theta.data(), p.half_sin.data(), p.half_vers.data(),
                         KernelPath::scalar);
  const auto state = body.state_view();
  const auto bonds = body.bond_view();
  const auto pass = simd_kernels<Real>().von_mises[int(kinematics)];
  const Real cross = form == BondVonMises::printed ? Real(1) : Real(0);
  for_each_chunk(body.size(),
                 [&](std::size_t b, std::size_t e) { pass(state, bonds, b, e, cross, p.von_mises.data()); });
}

template void evaluate_forces(const Body<float>&, Kinematics, const kernels::StateView<float>&,
                              const kernels::ForceView<float>&, KernelPath);
template void evaluate_forces(const Body<double>&, Kinematics, const kernels::StateView<double>&,
                              const kernels::ForceView<double>&, KernelPath);
template void evaluate_half_angles(std::size_t, const float*, float*, float*, KernelPath);
template void evaluate_half_angles(std::size_t, const double*, double*, double*, KernelPath);
template void evaluate_forces(Body<float>&, Kinematics, KernelPath);
template void evaluate_forces(Body<double>&, Kinematics, KernelPath);
template void evaluate_von_mises(Body<float>&, Kinematics, BondVonMises);
template void evaluate_von_mises(Body<double>&, Kinematics, BondVonMises);

}  // namespace mpstopo
