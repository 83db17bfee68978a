// xsimd kernels of the 3D force passes: the equations of force_kernels_3d_scalar.h (both
// instantiate kernels/bond_model_3d.h), one particle per lane, with the 2D kernels' loads (a run of
// neighbours by one load, a gather otherwise, the batch masks of BondView) and their rounding rules
// (kernels/force_kernels_simd.h): whole batches here, the remainder by the scalar twin.
#pragma once

#include "kernels/force_kernels_3d_scalar.h"
#include "kernels/force_kernels_simd.h"

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {
namespace simd {

// kernels::quaternion_of for a batch: the series and the closed form, selected per lane.
template <class Real>
inline Quaternion<Batch<Real>> quaternion_of(const Batch<Real>& tx, const Batch<Real>& ty,
                                             const Batch<Real>& tz) {
  using B = Batch<Real>;
  const B a2 = tx * tx + ty * ty + tz * tz;
  const auto small = a2 < B(Real(0.04));
  const B x2 = B(Real(0.25)) * a2;
  const B c_series =
      B(Real(1)) -
      x2 * (B(Real(1) / 2) - x2 * (B(Real(1) / 24) - x2 * (B(Real(1) / 720) - x2 * B(Real(1) / 40320))));
  const B s_series =
      B(Real(0.5)) *
      (B(Real(1)) -
       x2 * (B(Real(1) / 6) - x2 * (B(Real(1) / 120) - x2 * (B(Real(1) / 5040) - x2 * B(Real(1) / 362880)))));
  // Lanes on the series take a = 1 here, so that the closed form divides by no zero.
  const B a = xsimd::select(small, B(Real(1)), xsimd::sqrt(a2));
  const auto [sin_half, cos_half] = xsimd::sincos(B(Real(0.5)) * a);
  const B c = xsimd::select(small, c_series, cos_half);
  const B s = xsimd::select(small, s_series, sin_half / a);
  return {c, s * tx, s * ty, s * tz};
}

template <class Real>
void quaternions(const Real* tx, const Real* ty, const Real* tz, std::size_t begin, std::size_t end, Real* qw,
                 Real* qx, Real* qy, Real* qz) {
  constexpr std::size_t W = lanes<Real>;
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const auto q = quaternion_of<Real>(load(tx + i), load(ty + i), load(tz + i));
    store(qw + i, q.w), store(qx + i, q.x), store(qy + i, q.y), store(qz + i, q.z);
  }
  scalar::quaternions(tx, ty, tz, i, end, qw, qx, qy, qz);
}

// What a lane needs of its own particle: displacement, and the quaternion (finite) or the rotation
// vector in x, y, z of the quaternion's vector part (small; w unused).
template <class Real>
struct Own3 {
  Batch<Real> ux, uy, uz;
  Quaternion<Batch<Real>> q;
};

template <Kinematics K, class Real>
inline Own3<Real> load_own(const StateView3<Real>& s, std::size_t i) {
  if constexpr (K == Kinematics::finite)
    return {load(s.ux + i),
            load(s.uy + i),
            load(s.uz + i),
            {load(s.qw + i), load(s.qx + i), load(s.qy + i), load(s.qz + i)}};
  else
    return {load(s.ux + i),
            load(s.uy + i),
            load(s.uz + i),
            {Batch<Real>(Real(0)), load(s.tx + i), load(s.ty + i), load(s.tz + i)}};
}

template <Kinematics K, class Real>
inline BondKinematics3<Batch<Real>> bond_at(const StateView3<Real>& s, const SlotConstants<Real>& c,
                                            const std::int32_t* j, bool run, const Own3<Real>& own) {
  using B = Batch<Real>;
  const B dux = fetch(s.ux, j, run) - own.ux;
  const B duy = fetch(s.uy, j, run) - own.uy;
  const B duz = fetch(s.uz, j, run) - own.uz;
  if constexpr (K == Kinematics::finite) {
    const Quaternion<B> qj{fetch(s.qw, j, run), fetch(s.qx, j, run), fetch(s.qy, j, run),
                           fetch(s.qz, j, run)};
    return finite_bond(B(c.r0x), B(c.r0y), B(c.r0z), dux, duy, duz, own.q, qj);
  } else {
    const B h(Real(0.5));
    return small_bond(B(c.r0x), B(c.r0y), B(c.r0z), B(c.len0_2), dux, duy, duz,
                      h * (own.q.x + fetch(s.tx, j, run)), h * (own.q.y + fetch(s.ty, j, run)),
                      h * (own.q.z + fetch(s.tz, j, run)));
  }
}

template <Kinematics K, class Real>
inline Batch<Real> inverse_length2(const BondKinematics3<Batch<Real>>& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return fast_inverse(b.len2);
  else
    return Batch<Real>(c.inv_len0_2);
}

// Pass 1, (7).
template <Kinematics K, class Real>
void hydrostatic_pass(const StateView3<Real>& s, const BondView<Real>& table, std::size_t begin,
                      std::size_t end, Real* sigma_m) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Own3<Real> own = load_own<K>(s, i);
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
void force_pass(const StateView3<Real>& s, const BondView<Real>& table, const ForceView3<Real>& out,
                std::size_t begin, std::size_t end) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Own3<Real> own = load_own<K>(s, i);
    const Batch<Real> p_i = load(out.sigma_m + i);
    BondForce3<Batch<Real>> sum{zero, zero, zero, zero, zero, zero};
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, a.index, a.run, own);
      const Batch<Real> g = a.unit ? Batch<Real>(Real(1)) : load_factor<Real>(bonds.pair_factor + at);
      const Batch<Real> kd = g * Batch<Real>(c.dev_stiffness);
      const Batch<Real> p_j = fetch(out.sigma_m, a.index, a.run);
      Batch<Real> hyd = (p_i + p_j) * Batch<Real>(c.hydro_weight) * inverse_length2<K>(b, c);
      if (!a.present) hyd = xsimd::select(g != zero, hyd, zero);
      add_bond_force(b, kd, hyd, sum);
    }
    store(out.fx + i, sum.x), store(out.fy + i, sum.y), store(out.fz + i, sum.z);
    store(out.tx + i, sum.tx), store(out.ty + i, sum.ty), store(out.tz + i, sum.tz);
  }
  scalar::force_pass<K>(s, bonds, out, i, end);
}

// (18)-(19) in 3D.
template <Kinematics K, class Real>
void von_mises_pass(const StateView3<Real>& s, const BondView<Real>& table, std::size_t begin,
                    std::size_t end, Real* von_mises) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const Own3<Real> own = load_own<K>(s, i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, a.index, a.run, own);
      const Batch<Real> g = a.unit ? Batch<Real>(Real(1)) : load_factor<Real>(bonds.pair_factor + at);
      const Batch<Real> scale = g * Batch<Real>(c.bond_stress) * inverse_length2<K>(b, c);
      sum = xsimd::fma(Batch<Real>(c.vm_weight), bond_von_mises(b, scale), sum);  // g = 0: vm = 0
    }
    store(von_mises + i, sum);
  }
  scalar::von_mises_pass<K>(s, bonds, i, end, von_mises);
}

}  // namespace simd
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
