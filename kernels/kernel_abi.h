// The instruction set a translation unit is compiled for, as a namespace name.
//
// The kernels' functions live in `mpstopo::kernels::inline MPSTOPO_KERNEL_ABI`, so that the same
// kernel compiled for two instruction sets in one program (the engine's runtime dispatch builds
// one translation unit per instruction set, engine/model/simd_dispatch.h) has two names, and the
// linker can never keep the AVX-512 copy of a function for a caller that runs on any processor.
// The data types (kernels/kernel_views.h, Kinematics, BondKinematics) are the same for every
// instruction set and live outside it.
#pragma once

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__)
#define MPSTOPO_KERNEL_ABI abi_avx512bw
#elif defined(__AVX512F__)
#define MPSTOPO_KERNEL_ABI abi_avx512f
#elif defined(__AVX2__) && defined(__FMA__)
#define MPSTOPO_KERNEL_ABI abi_fma3_avx2
#elif defined(__AVX2__)
#define MPSTOPO_KERNEL_ABI abi_avx2
#elif defined(__AVX__)
#define MPSTOPO_KERNEL_ABI abi_avx
#elif defined(__SSE4_2__)
#define MPSTOPO_KERNEL_ABI abi_sse4_2
#elif defined(__SSE2__)
#define MPSTOPO_KERNEL_ABI abi_sse2
#else
#define MPSTOPO_KERNEL_ABI abi_generic
#endif

// The kernels' small helpers (where a slot's neighbours are, how a batch loads them) must be
// inlined into the loops over slots: called out of line they cost a call a slot and, because every
// vector register is the caller's to save, spill the batch's own values to the stack and back
// (measured: GCC 12 kept slot_access out of line in the 3D passes, a third of their time).
#if defined(__GNUC__) || defined(__clang__)
#define MPSTOPO_KERNEL_INLINE inline __attribute__((always_inline))
#else
#define MPSTOPO_KERNEL_INLINE inline
#endif
