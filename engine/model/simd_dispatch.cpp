#include "engine/model/simd_dispatch.h"

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <xsimd/xsimd.hpp>

#include "engine/model/errors.h"
#include "kernels/force_kernels_scalar.h"
#include "kernels/integrate_kernel.h"
#include "kernels/integrate_kernel_3d.h"

namespace mpstopo {

// Each defined in the translation unit of its instruction set.
#if defined(MPSTOPO_PORTABLE_SIMD)
template <>
SimdKernelTables SimdKernelsOf::operator()<xsimd::avx512bw>(xsimd::avx512bw) const;
template <>
SimdKernelTables SimdKernelsOf::operator()<xsimd::fma3<xsimd::avx2>>(xsimd::fma3<xsimd::avx2>) const;
template <>
SimdKernelTables SimdKernelsOf::operator()<xsimd::sse2>(xsimd::sse2) const;
#else
template <>
SimdKernelTables SimdKernelsOf::operator()<xsimd::default_arch>(xsimd::default_arch) const;
#endif

namespace {

// The instruction sets this build has kernels for, widest first (engine/CMakeLists.txt defines
// MPSTOPO_PORTABLE_SIMD for a portable build).
#if defined(MPSTOPO_PORTABLE_SIMD)
using Compiled = xsimd::arch_list<xsimd::avx512bw, xsimd::fma3<xsimd::avx2>, xsimd::sse2>;
#else
using Compiled = xsimd::arch_list<xsimd::default_arch>;
#endif

SimdKernelTables best_tables() { return xsimd::dispatch<Compiled>(SimdKernelsOf{})(); }

template <class Real>
const SimdKernels<Real>* of(const SimdKernelTables& t) {
  if constexpr (std::is_same_v<Real, float>)
    return t.single_precision;
  else
    return t.double_precision;
}

// Appends the tables of every listed instruction set the processor runs.
template <class Real, class... Archs>
void append_runnable(xsimd::arch_list<Archs...>, std::vector<const SimdKernels<Real>*>& out) {
  const auto available = xsimd::available_architectures();
  (
      [&] {
        if (Archs::version() <= available.best) out.push_back(of<Real>(SimdKernelsOf{}(Archs{})));
      }(),
      ...);
}

}  // namespace

template <class Real>
std::vector<const SimdKernels<Real>*> runnable_simd_kernels() {
  std::vector<const SimdKernels<Real>*> out;
  append_runnable<Real>(Compiled{}, out);
  return out;
}

template <class Real>
const SimdKernels<Real>& simd_kernels() {
  static const SimdKernels<Real>* const chosen = [] {
    const char* wanted = std::getenv("MPSTOPO_SIMD");
    if (!wanted || !*wanted) return of<Real>(best_tables());
    std::string choices;
    for (const SimdKernels<Real>* k : runnable_simd_kernels<Real>()) {
      if (std::strcmp(k->instruction_set, wanted) == 0) return k;
      choices += (choices.empty() ? "" : ", ") + std::string(k->instruction_set);
    }
    // The environment is the user's input: a bad value is an input error (exit status 2).
    throw InputError(std::string("MPSTOPO_SIMD=") + wanted +
                     ": expected an instruction set this build has and this processor runs: " + choices);
  }();
  return *chosen;
}

template <class Real>
const SimdKernels<Real>& kernel_table(KernelPath path) {
  static const SimdKernels<Real> scalar = [] {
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
    k.integrate = &scalar::integrate<Real>;
    k.quaternions = &scalar::quaternions<Real>;
    k.integrate3[0] = &scalar::integrate3<Kinematics::finite, Real>;
    k.integrate3[1] = &scalar::integrate3<Kinematics::small, Real>;
    k.hydrostatic3[0] = &scalar::hydrostatic_pass<Kinematics::finite, Real>;
    k.hydrostatic3[1] = &scalar::hydrostatic_pass<Kinematics::small, Real>;
    k.force3[0] = &scalar::force_pass<Kinematics::finite, Real>;
    k.force3[1] = &scalar::force_pass<Kinematics::small, Real>;
    k.von_mises3[0] = &scalar::von_mises_pass<Kinematics::finite, Real>;
    k.von_mises3[1] = &scalar::von_mises_pass<Kinematics::small, Real>;
    return k;
  }();
  return path == KernelPath::simd ? simd_kernels<Real>() : scalar;
}

template const SimdKernels<float>& kernel_table(KernelPath);
template const SimdKernels<double>& kernel_table(KernelPath);
template const SimdKernels<float>& simd_kernels();
template const SimdKernels<double>& simd_kernels();
template std::vector<const SimdKernels<float>*> runnable_simd_kernels();
template std::vector<const SimdKernels<double>*> runnable_simd_kernels();

}  // namespace mpstopo
