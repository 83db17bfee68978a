// xsimd kernels of the two force passes: the same equations as force_kernels_scalar.h (both
// instantiate kernels/bond_model.h), with one particle per lane. A lane reads slot k of its
// own particle. The neighbours of a batch are loaded with one plain load when they are a
// contiguous run (in a row-major lattice, all but the batches at row ends and surfaces) and
// gathered otherwise; a missing bond (pair factor 0) is masked out. 1 / |r|^2 and 1 / |r| come
// from the instruction set's estimates refined to full precision.
//
// Ranges are processed in whole batches and the remainder by the scalar twin, so a particle's
// result does not depend on where a thread's range begins, as long as ranges start at
// multiples of the lane count (the engine's chunks do).
#pragma once

#include "kernels/force_kernels_scalar.h"
#include "kernels/simd_ops.h"

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {
namespace simd {

template <class Real>
void half_angles(const Real* theta, std::size_t begin, std::size_t end, Real* half_sin, Real* half_vers) {
  constexpr std::size_t W = lanes<Real>;
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const auto [q, c] = xsimd::sincos(Batch<Real>(Real(0.25)) * load(theta + i));
    const Batch<Real> two_q = Batch<Real>(Real(2)) * q;
    store(half_sin + i, two_q * c);
    store(half_vers + i, two_q * q);
  }
  scalar::half_angles(theta, i, end, half_sin, half_vers);
}

// What a lane needs of its own particle: displacement, and the half-angle sine and versine
// (finite) or the rotation (small).
template <class Real>
struct Own {
  Batch<Real> ux, uy, a, b;
};

template <Kinematics K, class Real>
inline Own<Real> load_own(const StateView<Real>& s, std::size_t i) {
  if constexpr (K == Kinematics::finite)
    return {load(s.ux + i), load(s.uy + i), load(s.half_sin + i), load(s.half_vers + i)};
  else
    return {load(s.ux + i), load(s.uy + i), load(s.theta + i), Batch<Real>(Real(0))};
}

// The bond of slot k for the lanes of particles [i, i + W); j points at their neighbours (the
// first of them for a contiguous run).
template <Kinematics K, class Real>
inline BondKinematics<Batch<Real>> bond_at(const StateView<Real>& s, const SlotConstants<Real>& c,
                                           const std::int32_t* j, bool run, const Own<Real>& own) {
  const Batch<Real> dux = fetch(s.ux, j, run) - own.ux;
  const Batch<Real> duy = fetch(s.uy, j, run) - own.uy;
  if constexpr (K == Kinematics::finite)
    return finite_bond(Batch<Real>(c.r0x), Batch<Real>(c.r0y), dux, duy, own.a, own.b,
                       fetch(s.half_sin, j, run), fetch(s.half_vers, j, run));
  else
    return small_bond(Batch<Real>(c.r0x), Batch<Real>(c.r0y), Batch<Real>(c.len0_2), dux, duy,
                      Batch<Real>(Real(0.5)) * (own.a + fetch(s.theta, j, run)));
}

// Where the neighbours of slot k of the batch at particle i are, and whether the slot is bulk
// (all present with pair factor 1), from the batch masks of BondView when the table has them.
struct SlotAccess {
  const std::int32_t* index;  // the lanes' neighbours, or the first of a run
  bool run;                   // contiguous: index[0], index[0] + 1, ...
  bool present;               // every lane has the bond: no masking needed
  bool unit;                  // present, and every pair factor is 1
};

template <class Real>
inline SlotAccess slot_access(const BondView<Real>& bonds, std::size_t i, int k, std::size_t at) {
  if (!bonds.runs) {
    // Tested here on the indices alone, which says nothing of presence: a missing bond points
    // at its own particle, and a batch of those is contiguous too.
    const std::int32_t* j = bonds.neighbour + at;
    return {j, contiguous<Real>(j), false, false};
  }
  const std::size_t b = i / lanes<Real>;
  const bool run = (bonds.runs[b] >> k) & 1u;  // the table's runs are of present bonds
  if (!run) return {bonds.neighbour + at, false, false, false};
  return {bonds.run_start + b * std::size_t(bonds.slots) + std::size_t(k), true, true,
          bool((bonds.unit[b] >> k) & 1u)};
}

// Batch masks found for another lane count say nothing about these batches: test each batch.
template <class Real>
inline BondView<Real> masks_for_this_width(BondView<Real> bonds) {
  if (bonds.run_lanes != lanes<Real>) bonds.runs = nullptr, bonds.unit = nullptr, bonds.run_start = nullptr;
  return bonds;
}

template <Kinematics K, class Real>
inline Batch<Real> inverse_length2(const BondKinematics<Batch<Real>>& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return fast_inverse(b.len2);
  else
    return Batch<Real>(c.inv_len0_2);
}

// Pass 1, (7).
template <Kinematics K, class Real>
void hydrostatic_pass(const StateView<Real>& s, const BondView<Real>& table, std::size_t begin,
                      std::size_t end, Real* sigma_m) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Own<Real> own = load_own<K>(s, i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, a.index, a.run, own);
      Batch<Real> strain;
      if constexpr (K == Kinematics::finite)
        strain = stretch_times_length(b) * fast_inverse_sqrt(b.len2) * Batch<Real>(c.inv_len0);
      else
        strain = stretch_times_length(b) * Batch<Real>(c.inv_len0_2);
      if (!a.present) strain = xsimd::select(load_factor<Real>(bonds.pair_factor + at) != zero, strain, zero);
      sum = xsimd::fma(Batch<Real>(c.strain_weight), strain, sum);
    }
    store(sigma_m + i, sum);
  }
  scalar::hydrostatic_pass<K>(s, bonds, i, end, sigma_m);
}

// Pass 2, (8)-(14).
template <Kinematics K, class Real>
void force_pass(const StateView<Real>& s, const BondView<Real>& table, const Real* sigma_m, std::size_t begin,
                std::size_t end, Real* fx, Real* fy, Real* torque) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Own<Real> own = load_own<K>(s, i);
    const Batch<Real> p_i = load(sigma_m + i);
    BondForce<Batch<Real>> sum{zero, zero, zero};
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, a.index, a.run, own);
      const Batch<Real> g = a.unit ? Batch<Real>(Real(1)) : load_factor<Real>(bonds.pair_factor + at);
      const Batch<Real> kd = g * Batch<Real>(c.dev_stiffness);
      const Batch<Real> p_j = fetch(sigma_m, a.index, a.run);
      // A missing bond has g = 0: kd vanishes, and the hydrostatic term is masked.
      Batch<Real> hyd = (p_i + p_j) * Batch<Real>(c.hydro_weight) * inverse_length2<K>(b, c);
      if (!a.present) hyd = xsimd::select(g != zero, hyd, zero);
      add_bond_force(b, kd, hyd, sum);
    }
    store(fx + i, sum.x);
    store(fy + i, sum.y);
    store(torque + i, sum.torque);
  }
  scalar::force_pass<K>(s, bonds, sigma_m, i, end, fx, fy, torque);
}

// (18)-(19), von Mises stress.
template <Kinematics K, class Real>
void von_mises_pass(const StateView<Real>& s, const BondView<Real>& table, std::size_t begin, std::size_t end,
                    Real cross, Real* von_mises) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0)), three(Real(3)), cross_weight(cross);
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Own<Real> own = load_own<K>(s, i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, a.index, a.run, own);
      const Batch<Real> g = a.unit ? Batch<Real>(Real(1)) : load_factor<Real>(bonds.pair_factor + at);
      const Batch<Real> scale = g * Batch<Real>(c.bond_stress) * inverse_length2<K>(b, c);
      const Batch<Real> stretch = stretch_times_length(b) * scale;
      const Batch<Real> snx = stretch * b.rx, sny = stretch * b.ry;
      const Batch<Real> ss = shear_times_length(b) * scale * xsimd::sqrt(b.len2);
      const Batch<Real> vm = xsimd::sqrt(snx * snx + sny * sny - cross_weight * snx * sny + three * ss * ss);
      sum = xsimd::fma(Batch<Real>(c.vm_weight), vm, sum);  // a missing bond has g = 0: vm = 0
    }
    store(von_mises + i, sum);
  }
  scalar::von_mises_pass<K>(s, bonds, i, end, cross, von_mises);
}

}  // namespace simd
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
