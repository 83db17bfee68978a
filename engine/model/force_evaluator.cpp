#include "engine/model/force_evaluator.h"

#include "kernels/force_kernels_scalar.h"
#include "kernels/force_kernels_simd.h"

namespace mpstopo {
namespace {

template <Kinematics K, class Real, bool Simd>
void run_passes(Body<Real>& body, const kernels::StateView<Real>* other = nullptr) {
  auto& p = body.particles;
  const std::size_t n = body.size();
  if constexpr (K == Kinematics::finite) {
    for_each_chunk(n, [&](std::size_t b, std::size_t e) {
      if constexpr (Simd)
        kernels::simd::half_angles(p.theta.data(), b, e, p.half_sin.data(), p.half_vers.data());
      else
        kernels::scalar::half_angles(p.theta.data(), b, e, p.half_sin.data(), p.half_vers.data());
    });
  }
  const auto state = other ? *other : body.state_view();
  const auto bonds = body.bond_view();
  for_each_chunk(n, [&](std::size_t b, std::size_t e) {
    if constexpr (Simd)
      kernels::simd::hydrostatic_pass<K>(state, bonds, b, e, p.sigma_m.data());
    else
      kernels::scalar::hydrostatic_pass<K>(state, bonds, b, e, p.sigma_m.data());
  });
  for_each_chunk(n, [&](std::size_t b, std::size_t e) {
    if constexpr (Simd)
      kernels::simd::force_pass<K>(state, bonds, p.sigma_m.data(), b, e, p.fx.data(), p.fy.data(),
                                   p.torque.data());
    else
      kernels::scalar::force_pass<K>(state, bonds, p.sigma_m.data(), b, e, p.fx.data(), p.fy.data(),
                                     p.torque.data());
  });
}

template <Kinematics K, class Real>
void run_passes_for(Body<Real>& body, KernelPath path) {
  path == KernelPath::simd ? run_passes<K, Real, true>(body) : run_passes<K, Real, false>(body);
}

}  // namespace

template <class Real>
void evaluate_forces(Body<Real>& body, Kinematics kinematics, KernelPath path) {
  if (kinematics == Kinematics::finite)
    run_passes_for<Kinematics::finite>(body, path);
  else
    run_passes_for<Kinematics::small>(body, path);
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
  for_each_chunk(body.size(), [&](std::size_t b, std::size_t e) {
    if (kinematics == Kinematics::finite)
      kernels::simd::von_mises_pass<Kinematics::finite>(state, bonds, b, e, p.von_mises.data());
    else
      kernels::simd::von_mises_pass<Kinematics::small>(state, bonds, b, e, p.von_mises.data());
  });
}

template <class Real>
void evaluate_forces_of(Body<Real>& body, const kernels::StateView<Real>& state, KernelPath path) {
  path == KernelPath::simd ? run_passes<Kinematics::small, Real, true>(body, &state)
                           : run_passes<Kinematics::small, Real, false>(body, &state);
}

template void evaluate_forces_of(Body<float>&, const kernels::StateView<float>&, KernelPath);
template void evaluate_forces_of(Body<double>&, const kernels::StateView<double>&, KernelPath);
template void evaluate_forces(Body<float>&, Kinematics, KernelPath);
template void evaluate_forces(Body<double>&, Kinematics, KernelPath);
template void evaluate_von_mises(Body<float>&, Kinematics);
template void evaluate_von_mises(Body<double>&, Kinematics);

}  // namespace mpstopo
