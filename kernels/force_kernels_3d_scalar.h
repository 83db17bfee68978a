// Scalar reference kernels of the cubic lattice: the two passes of docs/MODEL.md (7) and (8)-(14)
// with the bonds of kernels/bond_model_3d.h, over the same slot-major bond table as 2D
// (kernels/kernel_views.h). The twins of force_kernels_3d_simd.h, pull style like 2D: a particle
// writes only its own outputs, so any partition among threads gives the same bits.
#pragma once

#include <cmath>
#include <cstddef>

#include "kernels/bond_model_3d.h"
#include "kernels/kernel_views.h"

namespace mpstopo::kernels {
inline namespace MPSTOPO_KERNEL_ABI {
namespace scalar {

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

// (u . e) / |r0|: the normal strain of (5).
template <Kinematics K, class Real>
inline Real normal_strain(const BondKinematics3<Real>& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return stretch_times_length(b) * inverse_sqrt(b.len2) * c.inv_len0;
  else
    return stretch_times_length(b) * c.inv_len0_2;
}

template <Kinematics K, class Real>
inline Real inverse_length2(const BondKinematics3<Real>& b, const SlotConstants<Real>& c) {
  if constexpr (K == Kinematics::finite)
    return inverse(b.len2);
  else
    return c.inv_len0_2;
}

// Pass 1, (7): hydrostatic stress of particles [begin, end).
template <Kinematics K, class Real>
void hydrostatic_pass(const StateView3<Real>& s, const BondView<Real>& bonds, std::size_t begin,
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

// Pass 2, (8)-(14): force and torque of particles [begin, end) given every sigma_m.
template <Kinematics K, class Real>
void force_pass(const StateView3<Real>& s, const BondView<Real>& bonds, const ForceView3<Real>& out,
                std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    const Real p_i = out.sigma_m[i];
    BondForce3<Real> sum;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const Real g = Real(bonds.pair_factor[at]);
      if (g == Real(0)) continue;
      const SlotConstants<Real>& c = bonds.slot[k];
      const std::size_t j = std::size_t(bonds.neighbour[at]);
      const auto b = bond_at<K>(s, c, i, j);
      const Real kd = g * c.dev_stiffness;
      const Real hyd = (p_i + out.sigma_m[j]) * c.hydro_weight * inverse_length2<K>(b, c);
      add_bond_force(b, kd, hyd, sum);
    }
    out.fx[i] = sum.x, out.fy[i] = sum.y, out.fz[i] = sum.z;
    out.tx[i] = sum.tx, out.ty[i] = sum.ty, out.tz[i] = sum.tz;
  }
}

// (18)-(19) in 3D (docs/MODEL.md section 4): von Mises stress of particles [begin, end).
template <Kinematics K, class Real>
void von_mises_pass(const StateView3<Real>& s, const BondView<Real>& bonds, std::size_t begin,
                    std::size_t end, Real* von_mises) {
  for (std::size_t i = begin; i < end; ++i) {
    Real sum = 0;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const Real g = Real(bonds.pair_factor[at]);
      if (g == Real(0)) continue;
      const SlotConstants<Real>& c = bonds.slot[k];
      const auto b = bond_at<K>(s, c, i, std::size_t(bonds.neighbour[at]));
      sum += c.vm_weight * bond_von_mises(b, g * c.bond_stress * inverse_length2<K>(b, c));
    }
    von_mises[i] = sum;
  }
}

}  // namespace scalar
}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
