// The few SIMD operations the kernels need beyond xsimd 8.1's arithmetic: loads of a lane's
// worth of neighbours through 32-bit indices. xsimd 8.1 gathers only with an index batch of
// the value's own width, so a double gather through int32 indices is written here with the
// instruction set's own intrinsic, and with a plain loop where there is none.
#pragma once

#include <cstdint>
#include <type_traits>
#include <xsimd/xsimd.hpp>

#include "kernels/bond_model.h"

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {

// Sums of products as fused multiply-adds: sum + a b, and sum + a1 b1 + a2 b2 with the second
// product added first (kernels/bond_model.h).
template <class Real, class A>
struct Accumulate<xsimd::batch<Real, A>> {
  using B = xsimd::batch<Real, A>;
  static B product(const B& a, const B& b, const B& sum) { return xsimd::fma(a, b, sum); }
  static B two_products(const B& a1, const B& b1, const B& a2, const B& b2, const B& sum) {
    return xsimd::fma(a1, b1, xsimd::fma(a2, b2, sum));
  }
};

}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {
namespace simd {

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

// A lane's worth of single-precision pair factors as a batch of Real.
template <class Real>
inline Batch<Real> load_factor(const float* p) {
  if constexpr (std::is_same_v<Real, float>) {
    return load(p);
  } else {
#if defined(__AVX512F__)
    if constexpr (std::is_base_of_v<xsimd::avx512f, Arch>)
      return Batch<Real>(_mm512_cvtps_pd(_mm256_loadu_ps(p)));
#endif
    alignas(Arch::alignment()) Real buffer[lanes<Real>];
    for (std::size_t l = 0; l < lanes<Real>; ++l) buffer[l] = Real(p[l]);
    return Batch<Real>::load_aligned(buffer);
  }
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

// Whether index[0..lanes) are index[0], index[0] + 1, ...: then the neighbours of a batch are
// one contiguous run and a plain load replaces the gather (in a row-major lattice most are).
template <class Real>
inline bool contiguous(const std::int32_t* index) {
#if defined(__AVX2__)
  const __m256i step = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i first = _mm256_set1_epi32(index[0]);
  bool all = true;
  for (std::size_t half = 0; half < lanes<Real>; half += 8) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index + half));
    const __m256i want = _mm256_add_epi32(first, _mm256_add_epi32(step, _mm256_set1_epi32(int(half))));
    all = all && _mm256_movemask_epi8(_mm256_cmpeq_epi32(v, want)) == -1;
  }
  if constexpr (lanes<Real> >= 8) return all;
#endif
  for (std::size_t l = 1; l < lanes<Real>; ++l)
    if (index[l] != index[0] + std::int32_t(l)) return false;
  return true;
}

// 1 / x and 1 / sqrt(x) to full precision: the instruction set's 14-bit estimate and Newton
// steps (two for double, one for float), instead of a division and a square root. Where there
// is no such estimate, the exact operations.
template <class Real>
inline Batch<Real> fast_inverse(const Batch<Real>& x) {
#if defined(__AVX512F__)
  if constexpr (std::is_base_of_v<xsimd::avx512f, Arch>) {
    Batch<Real> y;
    if constexpr (std::is_same_v<Real, double>)
      y = Batch<Real>(_mm512_rcp14_pd(x));
    else
      y = Batch<Real>(_mm512_rcp14_ps(x));
    const Batch<Real> two(Real(2));
    y = y * xsimd::fnma(x, y, two);
    if constexpr (std::is_same_v<Real, double>) y = y * xsimd::fnma(x, y, two);
    return y;
  }
#endif
  return Batch<Real>(Real(1)) / x;
}

template <class Real>
inline Batch<Real> fast_inverse_sqrt(const Batch<Real>& x) {
#if defined(__AVX512F__)
  if constexpr (std::is_base_of_v<xsimd::avx512f, Arch>) {
    Batch<Real> y;
    if constexpr (std::is_same_v<Real, double>)
      y = Batch<Real>(_mm512_rsqrt14_pd(x));
    else
      y = Batch<Real>(_mm512_rsqrt14_ps(x));
    const Batch<Real> half_x = Batch<Real>(Real(0.5)) * x, three_halves(Real(1.5));
    y = y * xsimd::fnma(half_x, y * y, three_halves);
    if constexpr (std::is_same_v<Real, double>) y = y * xsimd::fnma(half_x, y * y, three_halves);
    return y;
  }
#endif
  return Batch<Real>(Real(1)) / xsimd::sqrt(x);
}

}  // namespace simd
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
