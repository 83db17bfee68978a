#include "engine/model/force_evaluator.h"

#include "engine/model/simd_dispatch.h"
#include "kernels/force_kernels_scalar.h"

namespace mpstopo {
namespace {

// The scalar twins in the same shape as the dispatched SIMD kernels.
template <class Real>
SimdKernels<Real> scalar_kernels() {
  namespace scalar = kernels::scalar;
  SimdKernels<Real> k;
  k.instruction_set = "scalar";
  k.half_angles = &scalar::half_angles<Real>;
  k.hydrostatic[0] = &scalar::hydrostatic_pass<Kinematics::finite, Real>;
  k.hydrostatic[1] = &scalar::hydrostatic_pass<Kinematics::small, Real>;
  k.force[0] = &scalar::force_pass<Kinematics::finite, Real>;
  k.force[1] = &scalar::force_pass<Kinematics::small, Real>;
  k.von_mises[0] = &scalar::von_mises_pass<Kinematics::finite, Real>;
  k.von_mises[1] = &scalar::von_mises_pass<Kinematics::small, Real>;
  return k;
}

template <class Real>
const SimdKernels<Real>& kernels_for(KernelPath path) {
  static const SimdKernels<Real> scalar = scalar_kernels<Real>();
  return path == KernelPath::simd ? simd_kernels<Real>() : scalar;
}

template <class Real>
void run_passes(Body<Real>& body, Kinematics kinematics, const SimdKernels<Real>& k,
                const kernels::StateView<Real>* other = nullptr) {
  auto& p = body.particles;
  const std::size_t n = body.size();
  const int kin = int(kinematics);
  if (kinematics == Kinematics::finite)
    for_each_chunk(n, [&](std::size_t b, std::size_t e) {
      k.half_angles(p.theta.data(), b, e, p.half_sin.data(), p.half_vers.data());
    });
  const auto state = other ? *other : body.state_view();
  const auto bonds = body.bond_view();
  for_each_chunk(
      n, [&](std::size_t b, std::size_t e) { k.hydrostatic[kin](state, bonds, b, e, p.sigma_m.data()); });
  for_each_chunk(n, [&](std::size_t b, std::size_t e) {
    k.force[kin](state, bonds, p.sigma_m.data(), b, e, p.fx.data(), p.fy.data(), p.torque.data());
  });
}

}  // namespace

template <class Real>
void evaluate_forces(Body<Real>& body, Kinematics kinematics, KernelPath path) {
  run_passes(body, kinematics, kernels_for<Real>(path));
}

template <class Real>
void evaluate_von_mises(Body<Real>& body, Kinematics kinematics) {
  auto& p = body.particles;
  if (kinematics == Kinematics::finite)
    for_each_chunk(body.size(), [&](std::size_t b, std::size_t e) {
      kernels::scalar::half_angles(p.theta.data(), b, e, p.half_sin.data(), p.half_vers.data());
    });
  const auto state = body.state_view();
  const auto bonds = body.bond_view();
  const auto pass = simd_kernels<Real>().von_mises[int(kinematics)];
  for_each_chunk(body.size(),
                 [&](std::size_t b, std::size_t e) { pass(state, bonds, b, e, p.von_mises.data()); });
}

template <class Real>
void evaluate_forces_of(Body<Real>& body, const kernels::StateView<Real>& state, KernelPath path) {
  run_passes(body, Kinematics::small, kernels_for<Real>(path), &state);
}

template void evaluate_forces_of(Body<float>&, const kernels::StateView<float>&, KernelPath);
template void evaluate_forces_of(Body<double>&, const kernels::StateView<double>&, KernelPath);
template void evaluate_forces(Body<float>&, Kinematics, KernelPath);
template void evaluate_forces(Body<double>&, Kinematics, KernelPath);
template void evaluate_von_mises(Body<float>&, Kinematics);
template void evaluate_von_mises(Body<double>&, Kinematics);

}  // namespace mpstopo
