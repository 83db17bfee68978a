// Scalar reference kernels: one force evaluation is two passes over the bonds (docs/MODEL.md (7),
// then (8)-(14)). They are the twins the SIMD kernels (force_kernels_simd.h) are tested
// against, and the path for any lane count the SIMD kernels do not cover.
//
// Pull style: each particle reads its own bonds and writes only its own outputs, so any
// partition of [begin, end) among threads gives the same bits.
//
// The kinematics is a template flag, so that a scene pays only for what it uses.
#pragma once

#include <cmath>
#include <cstddef>

#include "kernels/bond_model.h"
#include "kernels/kernel_views.h"

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {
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

// (u . e) / |r0| of a bond: the normal strain of (5).
template <Kinematics K, class Real>
inline Real normal_strain(const BondKinematics<Real>& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return stretch_times_length(b) * inverse_sqrt(b.len2) * c.inv_len0;
  else
    return stretch_times_length(b) * c.inv_len0_2;
}

// 1 / |r|^2 of a bond: a slot constant for small kinematics.
template <Kinematics K, class Real>
inline Real inverse_length2(const BondKinematics<Real>& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return inverse(b.len2);
  else
    return c.inv_len0_2;
}

// Pass 1, (7): hydrostatic stress of particles [begin, end).
template <Kinematics K, class Real>
void hydrostatic_pass(const StateView<Real>& s, const BondView<Real>& bonds, std::size_t begin,
                      std::size_t end, Real* sigma_m) {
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

// Pass 2, (8)-(14): internal force and torque of particles [begin, end), given sigma_m of
// every particle they bond to.
template <Kinematics K, class Real>
void force_pass(const StateView<Real>& s, const BondView<Real>& bonds, const Real* sigma_m, std::size_t begin,
                std::size_t end, Real* fx, Real* fy, Real* torque) {
  for (std::size_t i = begin; i < end; ++i) {
    const Real p_i = sigma_m[i];
    BondForce<Real> sum;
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
    fx[i] = sum.x;
    fy[i] = sum.y;
    torque[i] = sum.torque;
  }
}

// (18)-(19): von Mises stress of particles [begin, end). The bond stresses carry the pair
// factor g, so that they are the stresses of the model that was solved. `cross` weighs the term
// sx sy of (18): 1 as printed, 0 for the von Mises stress of the bond's own stress state
// (docs/MODEL.md section 4).
template <Kinematics K, class Real>
void von_mises_pass(const StateView<Real>& s, const BondView<Real>& bonds, std::size_t begin, std::size_t end,
                    Real cross, Real* von_mises) {
  for (std::size_t i = begin; i < end; ++i) {
    Real sum = 0;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const Real g = Real(bonds.pair_factor[at]);
      if (g == Real(0)) continue;
      const SlotConstants<Real>& c = bonds.slot[k];
      const auto b = bond_at<K>(s, c, i, std::size_t(bonds.neighbour[at]));
      // sig_n = 2 mu (u.e) e / |r0|, ss = 2 mu (u.t) / |r0|; (u.e) e = (u.r) r / |r|^2.
      const Real inv2 = inverse_length2<K>(b, c);
      const Real scale = g * c.bond_stress * inv2;
      const Real stretch = stretch_times_length(b) * scale;
      const Real snx = stretch * b.rx;
      const Real sny = stretch * b.ry;
      const Real ss = shear_times_length(b) * scale * std::sqrt(b.len2);
      sum += c.vm_weight * std::sqrt(snx * snx + sny * sny - cross * snx * sny + Real(3) * ss * ss);
    }
    von_mises[i] = sum;
  }
}

}  // namespace scalar
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
