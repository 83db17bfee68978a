// xsimd kernels of the two force passes: the same equations as force_kernels_scalar.h (both
// instantiate kernels/bond_model.h), with one particle per lane. A lane reads slot k of its
// own particle, so the neighbours of a batch are gathered; a missing bond (pair factor 0) is
// masked out. Ranges are processed in whole batches and the remainder by the scalar twin, so
// a particle's result does not depend on where a thread's range begins, as long as ranges
// start at multiples of the lane count (the engine's chunks do).
#pragma once

#include "kernels/force_kernels_scalar.h"
#include "kernels/simd_ops.h"

namespace mpstopo::kernels::simd {

template <class Real>
void half_angles(const Real* theta, std::size_t begin, std::size_t end, Real* half_sin,
                 Real* half_vers) {
  constexpr std::size_t W = lanes<Real>;
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Batch<Real> t = load(theta + i);
    const Batch<Real> q = xsimd::sin(Batch<Real>(Real(0.25)) * t);
    store(half_sin + i, xsimd::sin(Batch<Real>(Real(0.5)) * t));
    store(half_vers + i, Batch<Real>(Real(2)) * q * q);
  }
  scalar::half_angles(theta, i, end, half_sin, half_vers);
}

// The bond of slot k for the lanes of particles [i, i + W).
template <Kinematics K, class Real>
inline BondKinematics<Batch<Real>> bond_at(const StateView<Real>& s, const SlotConstants<Real>& c,
                                           std::size_t i, const std::int32_t* j,
                                           const Batch<Real>& uxi, const Batch<Real>& uyi,
                                           const Batch<Real>& a_i, const Batch<Real>& b_i) {
  const Batch<Real> dux = gather(s.ux, j) - uxi;
  const Batch<Real> duy = gather(s.uy, j) - uyi;
  if constexpr (K == Kinematics::finite) {
    // a_i, b_i: sin and versine of the half angle of particle i.
    return finite_bond(Batch<Real>(c.r0x), Batch<Real>(c.r0y), dux, duy, a_i, b_i,
                       gather(s.half_sin, j), gather(s.half_vers, j));
  } else {
    // a_i: theta of particle i.
    (void)b_i;
    (void)i;
    return small_bond(Batch<Real>(c.r0x), Batch<Real>(c.r0y), Batch<Real>(c.inv_len0_2), dux,
                      duy, Batch<Real>(Real(0.5)) * (a_i + gather(s.theta, j)));
  }
}

template <Kinematics K, class Real>
inline void load_own(const StateView<Real>& s, std::size_t i, Batch<Real>& a_i, Batch<Real>& b_i) {
  if constexpr (K == Kinematics::finite) {
    a_i = load(s.half_sin + i);
    b_i = load(s.half_vers + i);
  } else {
    a_i = load(s.theta + i);
    b_i = Batch<Real>(Real(0));
  }
}

// Pass 1, (7).
template <Kinematics K, class Real>
void hydrostatic_pass(const StateView<Real>& s, const BondView<Real>& bonds, std::size_t begin,
                      std::size_t end, Real* sigma_m) {
  constexpr std::size_t W = lanes<Real>;
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Batch<Real> uxi = load(s.ux + i), uyi = load(s.uy + i);
    Batch<Real> a_i, b_i;
    load_own<K>(s, i, a_i, b_i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const auto b = bond_at<K>(s, c, i, bonds.neighbour + at, uxi, uyi, a_i, b_i);
      Batch<Real> strain;
      if constexpr (K == Kinematics::finite)
        strain = stretch_times_length(b) * xsimd::sqrt(b.inv_len2) * Batch<Real>(c.inv_len0);
      else
        strain = stretch_times_length(b) * Batch<Real>(c.inv_len0_2);
      const auto present = load(bonds.pair_factor + at) != zero;
      sum = xsimd::fma(Batch<Real>(c.strain_weight), xsimd::select(present, strain, zero), sum);
    }
    store(sigma_m + i, load(s.volume_factor + i) * sum);
  }
  scalar::hydrostatic_pass<K>(s, bonds, i, end, sigma_m);
}

// Pass 2, (8)-(14).
template <Kinematics K, class Real>
void force_pass(const StateView<Real>& s, const BondView<Real>& bonds, const Real* sigma_m,
                std::size_t begin, std::size_t end, Real* fx, Real* fy, Real* torque) {
  constexpr std::size_t W = lanes<Real>;
  const Batch<Real> zero(Real(0)), half(Real(0.5));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Batch<Real> uxi = load(s.ux + i), uyi = load(s.uy + i);
    Batch<Real> a_i, b_i;
    load_own<K>(s, i, a_i, b_i);
    const Batch<Real> p_i = load(s.volume_factor + i) * load(sigma_m + i);
    Batch<Real> sx = zero, sy = zero, st = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const std::int32_t* j = bonds.neighbour + at;
      const auto b = bond_at<K>(s, c, i, j, uxi, uyi, a_i, b_i);
      const Batch<Real> g = load(bonds.pair_factor + at);
      const Batch<Real> kd = g * Batch<Real>(c.dev_stiffness);
      const Batch<Real> p_j = gather(s.volume_factor, j) * gather(sigma_m, j);
      // A missing bond has g = 0: kd vanishes, and the hydrostatic term is masked.
      const Batch<Real> hyd = xsimd::select(g != zero, (p_i + p_j) * Batch<Real>(c.hydro_weight) * b.inv_len2, zero);
      sx = xsimd::fma(kd, b.ux, xsimd::fma(hyd, b.rx, sx));
      sy = xsimd::fma(kd, b.uy, xsimd::fma(hyd, b.ry, sy));
      st = xsimd::fma(half * kd, shear_times_length(b), st);
    }
    store(fx + i, sx);
    store(fy + i, sy);
    store(torque + i, st);
  }
  scalar::force_pass<K>(s, bonds, sigma_m, i, end, fx, fy, torque);
}

// (18)-(19), von Mises stress.
template <Kinematics K, class Real>
void von_mises_pass(const StateView<Real>& s, const BondView<Real>& bonds, std::size_t begin,
                    std::size_t end, Real* von_mises) {
  constexpr std::size_t W = lanes<Real>;
  const Batch<Real> zero(Real(0)), three(Real(3));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Batch<Real> uxi = load(s.ux + i), uyi = load(s.uy + i);
    Batch<Real> a_i, b_i;
    load_own<K>(s, i, a_i, b_i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const auto b = bond_at<K>(s, c, i, bonds.neighbour + at, uxi, uyi, a_i, b_i);
      const Batch<Real> g = load(bonds.pair_factor + at);
      const Batch<Real> scale = g * Batch<Real>(c.bond_stress) * b.inv_len2;
      const Batch<Real> stretch = stretch_times_length(b) * scale;
      const Batch<Real> snx = stretch * b.rx, sny = stretch * b.ry;
      const Batch<Real> ss = shear_times_length(b) * scale * xsimd::sqrt(Batch<Real>(Real(1)) / b.inv_len2);
      const Batch<Real> vm = xsimd::sqrt(snx * snx + sny * sny - snx * sny + three * ss * ss);
      sum = xsimd::fma(Batch<Real>(c.vm_weight), vm, sum);  // a missing bond has g = 0: vm = 0
    }
    store(von_mises + i, sum);
  }
  scalar::von_mises_pass<K>(s, bonds, i, end, von_mises);
}

}  // namespace mpstopo::kernels::simd
