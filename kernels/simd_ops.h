// The few SIMD operations the kernels need beyond xsimd 8.1's arithmetic: loads of a lane's
// worth of neighbours through 32-bit indices. xsimd 8.1 gathers only with an index batch of
// the value's own width, so a double gather through int32 indices is written here with the
// instruction set's own intrinsic, and with a plain loop where there is none.
#pragma once

#include <cstdint>
#include <type_traits>
#include <xsimd/xsimd.hpp>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace mpstopo::kernels::simd {

using Arch = xsimd::default_arch;
template <class Real>
using Batch = xsimd::batch<Real, Arch>;
template <class Real>
inline constexpr std::size_t lanes = Batch<Real>::size;

template <class Real>
inline Batch<Real> load(const Real* p) {
  return Batch<Real>::load_unaligned(p);
}

template <class Real>
inline void store(Real* p, const Batch<Real>& v) {
  v.store_unaligned(p);
}

// base[index[0]], ..., base[index[lanes - 1]].
template <class Real>
inline Batch<Real> gather(const Real* base, const std::int32_t* index) {
#if defined(__AVX512F__)
  if constexpr (std::is_base_of_v<xsimd::avx512f, Arch>) {
    if constexpr (std::is_same_v<Real, double>) {
      // The masked form with a zero source: the plain one starts from an undefined register,
      // which GCC 12 reports as uninitialised (GCC bug 105593).
      const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index));
      return Batch<Real>(_mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, i, base, 8));
    } else {
      const __m512i i = _mm512_loadu_si512(index);
      return Batch<Real>(_mm512_mask_i32gather_ps(_mm512_setzero_ps(), 0xFFFF, i, base, 4));
    }
  }
#endif
#if defined(__AVX2__)
  if constexpr (std::is_same_v<Arch, xsimd::avx2> || std::is_same_v<Arch, xsimd::fma3<xsimd::avx2>>) {
    if constexpr (std::is_same_v<Real, double>) {
      const __m128i i = _mm_loadu_si128(reinterpret_cast<const __m128i*>(index));
      return Batch<Real>(_mm256_i32gather_pd(base, i, 8));
    } else {
      const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index));
      return Batch<Real>(_mm256_i32gather_ps(base, i, 4));
    }
  }
#endif
  alignas(Arch::alignment()) Real buffer[lanes<Real>];
  for (std::size_t l = 0; l < lanes<Real>; ++l) buffer[l] = base[index[l]];
  return Batch<Real>::load_aligned(buffer);
}

}  // namespace mpstopo::kernels::simd
