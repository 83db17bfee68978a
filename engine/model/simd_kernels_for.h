// The tables of engine/model/simd_dispatch.h for the instruction set this translation unit is
// compiled for (xsimd::default_arch). Included by one small .cpp per instruction set, which names
// the xsimd architecture it expects, so that a flag that does not give it fails to compile.
#pragma once

#include <type_traits>

#include "engine/model/simd_dispatch.h"
#include "kernels/force_kernels_simd.h"
#include "kernels/integrate_kernel.h"
#include "kernels/integrate_kernel_3d.h"

namespace mpstopo {
namespace MPSTOPO_KERNEL_ABI {

template <class Real>
const SimdKernels<Real>* table() {
  using kernels::Kinematics;
  namespace simd = kernels::simd;
  static const SimdKernels<Real> kernels = [] {
    SimdKernels<Real> k;
    k.instruction_set = xsimd::default_arch::name();
    k.lanes = simd::lanes<Real>;
    k.half_angles = &simd::half_angles<Real>;
    k.hydrostatic[0] = &simd::hydrostatic_pass<Kinematics::finite, Real>;
    k.hydrostatic[1] = &simd::hydrostatic_pass<Kinematics::small, Real>;
    k.force[0] = &simd::force_pass<Kinematics::finite, Real>;
    k.force[1] = &simd::force_pass<Kinematics::small, Real>;
    k.von_mises[0] = &simd::von_mises_pass<Kinematics::finite, Real>;
    k.von_mises[1] = &simd::von_mises_pass<Kinematics::small, Real>;
    k.integrate = &simd::integrate<Real>;
    k.quaternions = &simd::quaternions<Real>;
    k.integrate3[0] = &simd::integrate3<Kinematics::finite, Real>;
    k.integrate3[1] = &simd::integrate3<Kinematics::small, Real>;
    k.hydrostatic3[0] = &simd::hydrostatic_pass<Kinematics::finite, Real>;
    k.hydrostatic3[1] = &simd::hydrostatic_pass<Kinematics::small, Real>;
    k.force3[0] = &simd::force_pass<Kinematics::finite, Real>;
    k.force3[1] = &simd::force_pass<Kinematics::small, Real>;
    k.von_mises3[0] = &simd::von_mises_pass<Kinematics::finite, Real>;
    k.von_mises3[1] = &simd::von_mises_pass<Kinematics::small, Real>;
    return k;
  }();
  return &kernels;
}

}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo

static_assert(int(mpstopo::kernels::Kinematics::finite) == 0 && int(mpstopo::kernels::Kinematics::small) == 1,
              "SimdKernels indexes its passes by Kinematics");

// Defines SimdKernelsOf::operator()<ARCH>, which must be the architecture the flags give.
#define MPSTOPO_DEFINE_SIMD_KERNELS(ARCH)                                                     \
  static_assert(std::is_same_v<xsimd::default_arch, ARCH>,                                    \
                "this file's compile flags do not give the instruction set it is named for"); \
  template <>                                                                                 \
  mpstopo::SimdKernelTables mpstopo::SimdKernelsOf::operator()<ARCH>(ARCH) const {            \
    return {MPSTOPO_KERNEL_ABI::table<float>(), MPSTOPO_KERNEL_ABI::table<double>()};         \
  }
