// The SIMD kernel tables for AVX2 with FMA: -march=x86-64-v3 (engine/CMakeLists.txt sets the flags).
#include "engine/model/simd_kernels_for.h"

MPSTOPO_DEFINE_SIMD_KERNELS(xsimd::fma3<xsimd::avx2>)
