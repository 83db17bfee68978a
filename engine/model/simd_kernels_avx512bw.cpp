// The SIMD kernel tables for AVX-512 (F, CD, DQ, BW, VL): -march=x86-64-v4 (engine/CMakeLists.txt sets the
// flags).
#include "engine/model/simd_kernels_for.h"

MPSTOPO_DEFINE_SIMD_KERNELS(xsimd::avx512bw)
