// xsimd kernels of the two force passes on both lattices: the same equations as
// force_kernels_scalar.h (both instantiate kernels/bond_model.h and kernels/bond_model_3d.h), with
// one particle per lane, and like them written once over the state view (the lattice's bond_at and
// force type). A lane reads slot k of its own particle. The neighbours of a batch are loaded with
// one plain load when they are a contiguous run (in a row-major lattice, all but the batches at row
// ends and surfaces), with one plain load and the missing lanes given their own particle's values
// when the present ones are (row ends and flat surfaces), and gathered otherwise; a missing bond
// (pair factor 0) is masked out. 1 / |r|^2 and 1 / |r| come from the instruction set's estimates
// refined to full precision.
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

// How a batch reads a column at its neighbours in one slot: gathered (a missing bond's index is its
// own particle), one plain load of a run, or one plain load of a partial run whose lanes outside
// `keep` take the lane's own value, which is what the gather would have read.
template <class Real>
struct Neighbours {
  const std::int32_t* index;  // the lanes' neighbours, or the first of a run
  bool run;
  bool masked;
  typename Batch<Real>::batch_bool_type keep;

  MPSTOPO_KERNEL_INLINE Batch<Real> operator()(const Real* base, const Batch<Real>& own) const {
    if (!run) return gather(base, index);
    const Batch<Real> v = load(base + index[0]);
    return masked ? xsimd::select(keep, v, own) : v;
  }
};

// What a lane needs of its own particle on the square lattice: displacement, and the half-angle
// sine and versine (finite) or the rotation (small).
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

// What a lane needs of its own particle on the cubic lattice: displacement, and the quaternion (finite) or
// the rotation vector in x, y, z of the quaternion's vector part (small; w unused).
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

// The bond of slot k for the lanes of particles [i, i + W); j points at their neighbours (the
// first of them for a contiguous run).
template <Kinematics K, class Real>
inline BondKinematics<Batch<Real>> bond_at(const StateView<Real>& s, const SlotConstants<Real>& c,
                                           const Neighbours<Real>& at, const Own<Real>& own) {
  const Batch<Real> dux = at(s.ux, own.ux) - own.ux;
  const Batch<Real> duy = at(s.uy, own.uy) - own.uy;
  if constexpr (K == Kinematics::finite)
    return finite_bond(Batch<Real>(c.r0x), Batch<Real>(c.r0y), dux, duy, own.a, own.b, at(s.half_sin, own.a),
                       at(s.half_vers, own.b));
  else
    return small_bond(Batch<Real>(c.r0x), Batch<Real>(c.r0y), Batch<Real>(c.len0_2), dux, duy,
                      Batch<Real>(Real(0.5)) * (own.a + at(s.theta, own.a)));
}

// The same on the cubic lattice, from the quaternions (finite) or the rotation vectors (small).
template <Kinematics K, class Real>
inline BondKinematics3<Batch<Real>> bond_at(const StateView3<Real>& s, const SlotConstants<Real>& c,
                                            const Neighbours<Real>& at, const Own3<Real>& own) {
  using B = Batch<Real>;
  const B dux = at(s.ux, own.ux) - own.ux;
  const B duy = at(s.uy, own.uy) - own.uy;
  const B duz = at(s.uz, own.uz) - own.uz;
  if constexpr (K == Kinematics::finite) {
    const Quaternion<B> qj{at(s.qw, own.q.w), at(s.qx, own.q.x), at(s.qy, own.q.y), at(s.qz, own.q.z)};
    return finite_bond(B(c.r0x), B(c.r0y), B(c.r0z), dux, duy, duz, own.q, qj);
  } else {
    const B h(Real(0.5));
    return small_bond(B(c.r0x), B(c.r0y), B(c.r0z), B(c.len0_2), dux, duy, duz,
                      h * (own.q.x + at(s.tx, own.q.x)), h * (own.q.y + at(s.ty, own.q.y)),
                      h * (own.q.z + at(s.tz, own.q.z)));
  }
}

// Where the neighbours of slot k of the batch at particle i are, and whether the slot is bulk
// (all present with pair factor 1), from the batch masks of BondView when the table has them.
struct SlotAccess {
  const std::int32_t* index;  // the lanes' neighbours, or the first of a run
  bool run;                   // contiguous: index[0], index[0] + 1, ...
  bool present;               // every lane has the bond: no masking needed
  bool unit;                  // present, and every pair factor is 1
  bool masked = false;        // a partial run: the lanes without the bond read their own particle
};

template <class Real>
MPSTOPO_KERNEL_INLINE SlotAccess slot_access(const BondView<Real>& bonds, std::size_t i, int k,
                                             std::size_t at) {
  if (!bonds.runs) {
    // Tested here on the indices alone, which says nothing of presence: a missing bond points
    // at its own particle, and a batch of those is contiguous too.
    const std::int32_t* j = bonds.neighbour + at;
    return {j, contiguous<Real>(j), false, false};
  }
  const std::size_t b = i / lanes<Real>;
  const std::int32_t* start = bonds.run_start + b * std::size_t(bonds.slots) + std::size_t(k);
  const bool run = (bonds.runs[b] >> k) & 1u;  // the table's runs are of present bonds
  if (!run) {
    if (bonds.partial && ((bonds.partial[b] >> k) & 1u)) return {start, true, false, false, true};
    return {bonds.neighbour + at, false, false, false};
  }
  return {start, true, true, bool((bonds.unit[b] >> k) & 1u)};
}

// The loads of slot k for a batch: the partial run's lanes to keep are those with a bond.
template <class Real>
MPSTOPO_KERNEL_INLINE Neighbours<Real> neighbours(const SlotAccess& a, const BondView<Real>& bonds,
                                                  std::size_t at) {
  Neighbours<Real> n{a.index, a.run, a.masked, {}};
  if (a.masked) n.keep = load_factor<Real>(bonds.pair_factor + at) != Batch<Real>(Real(0));
  return n;
}

// Batch masks found for another lane count say nothing about these batches: test each batch.
template <class Real>
inline BondView<Real> masks_for_this_width(BondView<Real> bonds) {
  if (bonds.run_lanes != lanes<Real>)
    bonds.runs = nullptr, bonds.unit = nullptr, bonds.run_start = nullptr, bonds.partial = nullptr;
  return bonds;
}

template <Kinematics K, class Bond, class Real>
inline Batch<Real> inverse_length2(const Bond& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return fast_inverse(b.len2);
  else
    return Batch<Real>(c.inv_len0_2);
}

// Pass 1, (7).
template <Kinematics K, class Real, class State>
void hydrostatic_pass(const State& s, const BondView<Real>& table, std::size_t begin, std::size_t end,
                      Real* sigma_m) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const auto own = load_own<K>(s, i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, neighbours(a, bonds, at), own);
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

// Pass 2, (8)-(14), for the whole batches of [begin, end): store(i, sum) writes the lanes of the
// batch at i; returns where the batches end (the remainder is the scalar twin's).
template <Kinematics K, class Real, class State, class Store>
std::size_t force_pass_with(const State& s, const BondView<Real>& table, const Real* sigma_m,
                            std::size_t begin, std::size_t end, const Store& store_sum) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const auto own = load_own<K>(s, i);
    const Batch<Real> p_i = load(sigma_m + i);
    auto sum = zero_force(s, zero);
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const Neighbours<Real> nb = neighbours(a, bonds, at);
      const auto b = bond_at<K>(s, c, nb, own);
      const Batch<Real> g = a.unit ? Batch<Real>(Real(1)) : load_factor<Real>(bonds.pair_factor + at);
      const Batch<Real> kd = g * Batch<Real>(c.dev_stiffness);
      const Batch<Real> p_j = nb(sigma_m, p_i);
      // A missing bond has g = 0: kd vanishes, and the hydrostatic term is masked.
      Batch<Real> hyd = (p_i + p_j) * Batch<Real>(c.hydro_weight) * inverse_length2<K>(b, c);
      if (!a.present) hyd = xsimd::select(g != zero, hyd, zero);
      add_bond_force(b, kd, hyd, sum);
    }
    store_sum(i, sum);
  }
  return i;
}

template <Kinematics K, class Real>
void force_pass(const StateView<Real>& s, const BondView<Real>& table, const Real* sigma_m, std::size_t begin,
                std::size_t end, Real* fx, Real* fy, Real* torque) {
  const std::size_t i = force_pass_with<K>(s, table, sigma_m, begin, end,
                                           [&](std::size_t at, const BondForce<Batch<Real>>& sum) {
                                             store(fx + at, sum.x);
                                             store(fy + at, sum.y);
                                             store(torque + at, sum.torque);
                                           });
  scalar::force_pass<K>(s, masks_for_this_width(table), sigma_m, i, end, fx, fy, torque);
}

template <Kinematics K, class Real>
void force_pass(const StateView3<Real>& s, const BondView<Real>& table, const ForceView3<Real>& out,
                std::size_t begin, std::size_t end) {
  const std::size_t i = force_pass_with<K>(
      s, table, out.sigma_m, begin, end, [&](std::size_t at, const BondForce3<Batch<Real>>& sum) {
        store(out.fx + at, sum.x), store(out.fy + at, sum.y), store(out.fz + at, sum.z);
        store(out.tx + at, sum.tx), store(out.ty + at, sum.ty), store(out.tz + at, sum.tz);
      });
  scalar::force_pass<K>(s, masks_for_this_width(table), out, i, end);
}

// (18)-(19), von Mises stress, for the whole batches of [begin, end): the weighted mean of the
// bonds' bond_vm(b, scale); returns where the batches end (the remainder is the scalar twin's).
template <Kinematics K, class Real, class State, class BondVonMises>
std::size_t von_mises_pass_with(const State& s, const BondView<Real>& table, std::size_t begin,
                                std::size_t end, Real* von_mises, const BondVonMises& bond_vm) {
  constexpr std::size_t W = lanes<Real>;
  const BondView<Real> bonds = masks_for_this_width(table);
  const Batch<Real> zero(Real(0));
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    const auto own = load_own<K>(s, i);
    Batch<Real> sum = zero;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const SlotConstants<Real>& c = bonds.slot[k];
      const SlotAccess a = slot_access(bonds, i, k, at);
      const auto b = bond_at<K>(s, c, neighbours(a, bonds, at), own);
      const Batch<Real> g = a.unit ? Batch<Real>(Real(1)) : load_factor<Real>(bonds.pair_factor + at);
      const Batch<Real> scale = g * Batch<Real>(c.bond_stress) * inverse_length2<K>(b, c);
      sum = xsimd::fma(Batch<Real>(c.vm_weight), bond_vm(b, scale), sum);  // a missing bond has g = 0: vm = 0
    }
    store(von_mises + i, sum);
  }
  return i;
}

template <Kinematics K, class Real>
void von_mises_pass(const StateView<Real>& s, const BondView<Real>& table, std::size_t begin, std::size_t end,
                    Real cross, Real* von_mises) {
  const Batch<Real> three(Real(3)), cross_weight(cross);
  const std::size_t i = von_mises_pass_with<K>(
      s, table, begin, end, von_mises, [&](const BondKinematics<Batch<Real>>& b, const Batch<Real>& scale) {
        const Batch<Real> stretch = stretch_times_length(b) * scale;
        const Batch<Real> snx = stretch * b.rx, sny = stretch * b.ry;
        const Batch<Real> ss = shear_times_length(b) * scale * xsimd::sqrt(b.len2);
        return xsimd::sqrt(snx * snx + sny * sny - cross_weight * snx * sny + three * ss * ss);
      });
  scalar::von_mises_pass<K>(s, masks_for_this_width(table), i, end, cross, von_mises);
}

template <Kinematics K, class Real>
void von_mises_pass(const StateView3<Real>& s, const BondView<Real>& table, std::size_t begin,
                    std::size_t end, Real* von_mises) {
  const std::size_t i = von_mises_pass_with<K>(
      s, table, begin, end, von_mises, [](const BondKinematics3<Batch<Real>>& b, const Batch<Real>& scale) {
        return bond_von_mises(b, scale);
      });
  scalar::von_mises_pass<K>(s, masks_for_this_width(table), i, end, von_mises);
}

}  // namespace simd
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
