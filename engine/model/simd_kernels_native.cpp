// The SIMD kernel tables for the building machine (-march=native), in a native build (engine/CMakeLists.txt
// sets the flags).
#include "engine/model/simd_kernels_for.h"

MPSTOPO_DEFINE_SIMD_KERNELS(xsimd::default_arch)
