// The SIMD kernel tables for SSE2, the x86-64 baseline: no flags (engine/CMakeLists.txt sets the flags).
#include "engine/model/simd_kernels_for.h"

MPSTOPO_DEFINE_SIMD_KERNELS(xsimd::sse2)
