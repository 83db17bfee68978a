// Scalar reference kernels of both lattices: one force evaluation is two passes over the bonds
// (docs/MODEL.md (7), then (8)-(14)), the bonds of kernels/bond_model.h on the square lattice and
// of kernels/bond_model_3d.h on the cubic one. The passes are written once, over the state view:
// what differs between the lattices is how a bond is formed from the state (bond_at) and what a
// particle's force is (BondForce, BondForce3); the von Mises passes differ in their formula. They
// are the twins the SIMD kernels (force_kernels_simd.h) are tested against, and the path for any
// lane count the SIMD kernels do not cover.
//
// Pull style: each particle reads its own bonds and writes only its own outputs, so any
// partition of [begin, end) among threads gives the same bits.
//
// The kinematics is a template flag, so that a scene pays only for what it uses.
#pragma once

#include <cmath>
#include <cstddef>

#include "kernels/bond_model.h"
#include "kernels/bond_model_3d.h"
#include "kernels/kernel_views.h"

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {

// The force and torque a particle's bonds sum to, on each lattice, from zero.
template <class T, class Real>
inline BondForce<T> zero_force(const StateView<Real>&, const T& zero) {
  return {zero, zero, zero};
}
template <class T, class Real>
inline BondForce3<T> zero_force(const StateView3<Real>&, const T& zero) {
  return {zero, zero, zero, zero, zero, zero};
}

namespace scalar {

// sin(theta/2) and 1 - cos(theta/2) = 2 sin^2(theta/4) per particle (finite kinematics).
template <class Real>
void half_angles(const Real* theta, std::size_t begin, std::size_t end, Real* half_sin, Real* half_vers) {
  for (std::size_t i = begin; i < end; ++i) {
    const Real q = std::sin(Real(0.25) * theta[i]), c = std::cos(Real(0.25) * theta[i]);
    half_sin[i] = Real(2) * q * c;
    half_vers[i] = Real(2) * q * q;
  }
}

// The unit quaternion of every rotation vector in [begin, end) (finite kinematics).
template <class Real>
void quaternions(const Real* tx, const Real* ty, const Real* tz, std::size_t begin, std::size_t end, Real* qw,
                 Real* qx, Real* qy, Real* qz) {
  for (std::size_t i = begin; i < end; ++i) {
    const Quaternion<Real> q = quaternion_of(tx[i], ty[i], tz[i]);
    qw[i] = q.w, qx[i] = q.x, qy[i] = q.y, qz[i] = q.z;
  }
}

template <class Real>
inline Quaternion<Real> quaternion_at(const StateView3<Real>& s, std::size_t i) {
  return {s.qw[i], s.qx[i], s.qy[i], s.qz[i]};
}

// The bond of slot k from particle i to j, with the rotation removed: the square lattice's from
// the half-angle functions (finite) or the rotations (small), the cubic lattice's from the
// quaternions (finite) or the rotation vectors (small).
template <Kinematics K, class Real>
inline BondKinematics<Real> bond_at(const StateView<Real>& s, const SlotConstants<Real>& c, std::size_t i,
                                    std::size_t j) {
  const Real dux = s.ux[j] - s.ux[i];
  const Real duy = s.uy[j] - s.uy[i];
  if constexpr (K == Kinematics::finite) {
    return finite_bond(c.r0x, c.r0y, dux, duy, s.half_sin[i], s.half_vers[i], s.half_sin[j], s.half_vers[j]);
  } else {
    return small_bond(c.r0x, c.r0y, c.len0_2, dux, duy, Real(0.5) * (s.theta[i] + s.theta[j]));
  }
}

template <Kinematics K, class Real>
inline BondKinematics3<Real> bond_at(const StateView3<Real>& s, const SlotConstants<Real>& c, std::size_t i,
                                     std::size_t j) {
  const Real dux = s.ux[j] - s.ux[i], duy = s.uy[j] - s.uy[i], duz = s.uz[j] - s.uz[i];
  if constexpr (K == Kinematics::finite) {
    return finite_bond(c.r0x, c.r0y, c.r0z, dux, duy, duz, quaternion_at(s, i), quaternion_at(s, j));
  } else {
    const Real h(0.5);
    return small_bond(c.r0x, c.r0y, c.r0z, c.len0_2, dux, duy, duz, h * (s.tx[i] + s.tx[j]),
                      h * (s.ty[i] + s.ty[j]), h * (s.tz[i] + s.tz[j]));
  }
}

// (u . e) / |r0| of a bond: the normal strain of (5).
template <Kinematics K, class Bond, class Real>
inline Real normal_strain(const Bond& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return stretch_times_length(b) * inverse_sqrt(b.len2) * c.inv_len0;
  else
    return stretch_times_length(b) * c.inv_len0_2;
}

// 1 / |r|^2 of a bond: a slot constant for small kinematics.
template <Kinematics K, class Bond, class Real>
inline Real inverse_length2(const Bond& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return inverse(b.len2);
  else
    return c.inv_len0_2;
}

// Pass 1, (7): hydrostatic stress of particles [begin, end).
template <Kinematics K, class Real, class State>
void hydrostatic_pass(const State& s, const BondView<Real>& bonds, std::size_t begin, std::size_t end,
                      Real* sigma_m) {
  for (std::size_t i = begin; i < end; ++i) {
    Real sum = 0;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      if (bonds.pair_factor[at] == 0.0f) continue;
      const SlotConstants<Real>& c = bonds.slot[k];
      const auto b = bond_at<K>(s, c, i, std::size_t(bonds.neighbour[at]));
      sum += c.strain_weight * normal_strain<K>(b, c);
    }
    sigma_m[i] = sum;
  }
}

// Pass 2, (8)-(14): internal force and torque of particles [begin, end), given sigma_m of every
// particle they bond to; store(i, sum) writes particle i's.
template <Kinematics K, class Real, class State, class Store>
void force_pass_with(const State& s, const BondView<Real>& bonds, const Real* sigma_m, std::size_t begin,
                     std::size_t end, const Store& store) {
  for (std::size_t i = begin; i < end; ++i) {
    const Real p_i = sigma_m[i];
    auto sum = zero_force(s, Real(0));
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const Real g = Real(bonds.pair_factor[at]);
      if (g == Real(0)) continue;
      const SlotConstants<Real>& c = bonds.slot[k];
      const std::size_t j = std::size_t(bonds.neighbour[at]);
      const auto b = bond_at<K>(s, c, i, j);
      const Real kd = g * c.dev_stiffness;
      const Real hyd = (p_i + sigma_m[j]) * c.hydro_weight * inverse_length2<K>(b, c);
      add_bond_force(b, kd, hyd, sum);
    }
    store(i, sum);
  }
}

// Pass 2 on the square lattice: force (fx, fy) and torque.
template <Kinematics K, class Real>
void force_pass(const StateView<Real>& s, const BondView<Real>& bonds, const Real* sigma_m, std::size_t begin,
                std::size_t end, Real* fx, Real* fy, Real* torque) {
  force_pass_with<K>(s, bonds, sigma_m, begin, end, [&](std::size_t i, const BondForce<Real>& sum) {
    fx[i] = sum.x;
    fy[i] = sum.y;
    torque[i] = sum.torque;
  });
}

// Pass 2 on the cubic lattice: force and torque vectors, sigma_m read from `out`.
template <Kinematics K, class Real>
void force_pass(const StateView3<Real>& s, const BondView<Real>& bonds, const ForceView3<Real>& out,
                std::size_t begin, std::size_t end) {
  force_pass_with<K>(s, bonds, out.sigma_m, begin, end, [&](std::size_t i, const BondForce3<Real>& sum) {
    out.fx[i] = sum.x, out.fy[i] = sum.y, out.fz[i] = sum.z;
    out.tx[i] = sum.tx, out.ty[i] = sum.ty, out.tz[i] = sum.tz;
  });
}

// (18)-(19): von Mises stress of particles [begin, end), the weighted mean of their bonds'
// bond_vm(b, scale), scale = g (2 mu / |r0|) / |r|^2. The bond stresses carry the pair factor g, so
// that they are the stresses of the model that was solved.
template <Kinematics K, class Real, class State, class BondVonMises>
void von_mises_pass_with(const State& s, const BondView<Real>& bonds, std::size_t begin, std::size_t end,
                         Real* von_mises, const BondVonMises& bond_vm) {
  for (std::size_t i = begin; i < end; ++i) {
    Real sum = 0;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const Real g = Real(bonds.pair_factor[at]);
      if (g == Real(0)) continue;
      const SlotConstants<Real>& c = bonds.slot[k];
      const auto b = bond_at<K>(s, c, i, std::size_t(bonds.neighbour[at]));
      sum += c.vm_weight * bond_vm(b, g * c.bond_stress * inverse_length2<K>(b, c));
    }
    von_mises[i] = sum;
  }
}

// On the square lattice, (18) with `cross` weighing its term sx sy: 1 as printed, 0 for the von
// Mises stress of the bond's own stress state (docs/MODEL.md section 4).
template <Kinematics K, class Real>
void von_mises_pass(const StateView<Real>& s, const BondView<Real>& bonds, std::size_t begin, std::size_t end,
                    Real cross, Real* von_mises) {
  von_mises_pass_with<K>(s, bonds, begin, end, von_mises, [cross](const BondKinematics<Real>& b, Real scale) {
    // sig_n = 2 mu (u.e) e / |r0|, ss = 2 mu (u.t) / |r0|; (u.e) e = (u.r) r / |r|^2.
    const Real stretch = stretch_times_length(b) * scale;
    const Real snx = stretch * b.rx;
    const Real sny = stretch * b.ry;
    const Real ss = shear_times_length(b) * scale * std::sqrt(b.len2);
    return std::sqrt(snx * snx + sny * sny - cross * snx * sny + Real(3) * ss * ss);
  });
}

// On the cubic lattice (docs/MODEL.md section 6): sqrt(sig_n^2 + 3 tau_s^2) of each bond.
template <Kinematics K, class Real>
void von_mises_pass(const StateView3<Real>& s, const BondView<Real>& bonds, std::size_t begin,
                    std::size_t end, Real* von_mises) {
  von_mises_pass_with<K>(s, bonds, begin, end, von_mises,
                         [](const BondKinematics3<Real>& b, Real scale) { return bond_von_mises(b, scale); });
}

}  // namespace scalar
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
