// The SIMD kernels the engine runs: those of the widest instruction set the processor has,
// chosen once at run time.
//
// A portable build (MPSTOPO_NATIVE off, as a distribution or a consumer builds it) compiles the
// xsimd kernels once per instruction set, each in a translation unit of its own with that
// instruction set's flags (AVX-512: x86-64-v4; AVX2 with FMA: x86-64-v3; SSE2, the x86-64
// baseline), and xsimd::dispatch picks the widest one this processor runs. A native build
// (-march=native) compiles them once, for the building machine. The kernels reach the engine as
// a table of plain function pointers, one call per chunk of 1024 particles.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/model/force_evaluator.h"
#include "kernels/kernel_views.h"

namespace mpstopo {

template <class Real>
struct SimdKernels {
  using StateView = kernels::StateView<Real>;
  using BondView = kernels::BondView<Real>;
  const char* instruction_set = "";  // xsimd's name of it, e.g. "avx512bw"
  std::size_t lanes = 1;             // particles per batch
  void (*half_angles)(const Real* theta, std::size_t begin, std::size_t end, Real* half_sin,
                      Real* half_vers) = nullptr;
  // Indexed by kernels::Kinematics (finite = 0, small = 1).
  void (*hydrostatic[2])(const StateView&, const BondView&, std::size_t begin, std::size_t end,
                         Real* sigma_m) = {};
  void (*force[2])(const StateView&, const BondView&, const Real* sigma_m, std::size_t begin, std::size_t end,
                   Real* fx, Real* fy, Real* torque) = {};
  void (*von_mises[2])(const StateView&, const BondView&, std::size_t begin, std::size_t end, Real cross,
                       Real* von_mises) = {};
  void (*integrate)(const kernels::IntegrateView<Real>&, const kernels::IntegrateConstants<Real>&,
                    std::size_t begin, std::size_t end) = nullptr;

  // The cubic lattice's passes (kernels/force_kernels_simd.h, written once for both lattices), indexed the
  // same way.
  using StateView3 = kernels::StateView3<Real>;
  using ForceView3 = kernels::ForceView3<Real>;
  void (*quaternions)(const Real* tx, const Real* ty, const Real* tz, std::size_t begin, std::size_t end,
                      Real* qw, Real* qx, Real* qy, Real* qz) = nullptr;
  void (*hydrostatic3[2])(const StateView3&, const BondView&, std::size_t begin, std::size_t end,
                          Real* sigma_m) = {};
  void (*force3[2])(const StateView3&, const BondView&, const ForceView3&, std::size_t begin,
                    std::size_t end) = {};
  void (*von_mises3[2])(const StateView3&, const BondView&, std::size_t begin, std::size_t end,
                        Real* von_mises) = {};
  void (*integrate3[2])(const kernels::IntegrateView3<Real>&, const kernels::IntegrateConstants<Real>&,
                        std::size_t begin, std::size_t end) = {};
};

// The kernels of the widest instruction set that this build has and this processor runs, or of
// the one the environment variable MPSTOPO_SIMD names (xsimd's name: "avx512bw", "fma3+avx2",
// "sse2"), to compare instruction sets in one build. Chosen at the first call; throws
// std::invalid_argument, naming the choices, if MPSTOPO_SIMD names none of them.
template <class Real>
const SimdKernels<Real>& simd_kernels();

// The kernels of a path: simd_kernels(), or the scalar twins in the same table.
template <class Real>
const SimdKernels<Real>& kernel_table(KernelPath path);

// Every instruction set this build has kernels for and this processor runs, widest first (the
// first is simd_kernels()): for the tests that hold each against the scalar twins.
template <class Real>
std::vector<const SimdKernels<Real>*> runnable_simd_kernels();

// What xsimd::dispatch calls: the tables of one instruction set, defined in that instruction
// set's translation unit (engine/model/simd_kernels_for.h).
struct SimdKernelTables {
  const SimdKernels<float>* single_precision;
  const SimdKernels<double>* double_precision;
};
struct SimdKernelsOf {
  template <class Arch>
  SimdKernelTables operator()(Arch) const;
};

}  // namespace mpstopo
