// The MPS elastic bond model of docs/MODEL.md sections 1-2, one bond at a time.
//
// Everything here is generic over the value type T, so the same equations are instantiated
// by the scalar kernels (T = float or double), the SIMD kernels (T = xsimd::batch) and the
// tangent assembly (T = a dual number). The kernels differ only in how they load and store.
//
// For a bond i -> j with reference vector r0 = r0_ij (a lattice offset times l0):
//
//   rotation removed (finite kinematics, objective):
//     u_ij = r_ij - R(thetabar) r0,   thetabar = (theta_i + theta_j) / 2
//   linearised (small kinematics):
//     u_ij = (r_ij - r0) - thetabar e_z x r0,  with e_ij taken from r0
//
//   (5)-(6)  sig_n + sig_s = 2 mu (eps_n + eps_s) = 2 mu u_ij / |r0|, because e and t span
//            the plane; only the shear part enters the torque.
//   (7)      sig_m_i = lambda (d/n0) sum_j w_ij (u_ij . e_ij) / |r0|
//   (8)-(11) F_i = sum_j [ g_ij K_dev u_ij + (sig_m_i + sig_m_j) H e_ij / |r_ij| ]
//            with K_dev = 4 mu d V w / (n0 |r0|^2) and H = d V w / n0 (V = l0^2 t);
//            m a_i = F_i with m = rho V, which is (8)-(11) multiplied by m.
//   (12)-(14) tau_i = 1/2 sum_j r_ij x (g_ij K_dev (u_ij . t_ij) t_ij)
//                   = 1/2 sum_j g_ij K_dev (r_ij x u_ij)
//
// g_ij, the pair stiffness factor, is the surface correction (engine/model/surface_correction.h);
// it is 1 in the bulk and for surface_correction = "none".
//
// Accuracy of the rotation: the particle stores s = sin(theta/2) and
// k = 1 - cos(theta/2) = 2 sin^2(theta/4). With them 1 - cos(thetabar) and sin(thetabar)
// follow from the angle-sum formulas without forming 1 - cos of a small angle, so u_ij keeps
// its relative accuracy for small strains even in single precision.
#pragma once

#include <cmath>

#include "kernels/kernel_abi.h"
#include "kernels/kernel_views.h"

namespace mpstopo::kernels {

// What a bond contributes, in the order the two passes need it.
template <class T>
struct BondKinematics {
  T ux, uy;  // u_ij, the relative displacement with the rotation removed
  T rx, ry;  // bond vector used for directions: r_ij (finite) or r0_ij (small)
  T len2;    // |r|^2 of that vector; the callers invert it as they need (see below)
};

// Force and torque on particle i, summed over its bonds.
template <class T>
struct BondForce {
  T x{}, y{}, torque{};
};

inline namespace MPSTOPO_KERNEL_ABI {

// 1 / x and 1 / sqrt(x), exact, for every value type. Where the SIMD kernels invert a batch
// themselves (1 / |r|^2, 1 / |r|) they call simd::fast_inverse and fast_inverse_sqrt instead, the
// instruction set's estimates refined to full precision (kernels/simd_ops.h); the 3D bond's
// quaternion scale keeps this division in every kernel (measured: the estimate there left the 3D
// kernel's speed as it was).
template <class T>
inline T inverse(const T& x) {
  return T(1) / x;
}
template <class T>
inline T inverse_sqrt(const T& x) {
  using std::sqrt;
  return T(1) / sqrt(x);
}

// u_ij for finite kinematics from the displacement difference (uj - ui) and the half-angle
// functions of both particles.
template <class T, class C>
inline BondKinematics<T> finite_bond(C r0x, C r0y, T dux, T duy, T sin_i, T vers_i, T sin_j, T vers_j) {
  // 1 - cos(a + b) and sin(a + b) for a = theta_i / 2, b = theta_j / 2.
  const T one_minus_cos = vers_i + vers_j - vers_i * vers_j + sin_i * sin_j;
  const T sin_bar = sin_i + sin_j - sin_i * vers_j - vers_i * sin_j;
  BondKinematics<T> b;
  b.ux = dux + one_minus_cos * r0x + sin_bar * r0y;
  b.uy = duy + one_minus_cos * r0y - sin_bar * r0x;
  b.rx = r0x + dux;
  b.ry = r0y + duy;
  b.len2 = b.rx * b.rx + b.ry * b.ry;
  return b;
}

// u_ij for small kinematics; directions from r0, so |r|^2 is a per-slot constant.
template <class T, class C>
inline BondKinematics<T> small_bond(C r0x, C r0y, C len0_2, T dux, T duy, T theta_bar) {
  BondKinematics<T> b;
  b.ux = dux + theta_bar * r0y;
  b.uy = duy - theta_bar * r0x;
  b.rx = T(r0x);
  b.ry = T(r0y);
  b.len2 = T(len0_2);
  return b;
}

// (u . e) |r|: the normal stretch times the bond length. Pass 1 needs (u . e) / |r0|.
template <class T>
inline T stretch_times_length(const BondKinematics<T>& b) {
  return b.ux * b.rx + b.uy * b.ry;
}

// r x u (z component) = |r| (u . t): the shear stretch times the bond length.
template <class T>
inline T shear_times_length(const BondKinematics<T>& b) {
  return b.rx * b.uy - b.ry * b.ux;
}

// How a kernel adds products to a sum: plain arithmetic, in this order, for scalars and dual
// numbers; kernels/simd_ops.h specialises it for batches with fused multiply-adds. Each kernel
// keeps its own rounding, and every kernel and the tangent share the expressions below.
template <class T>
struct Accumulate {
  static T product(const T& a, const T& b, const T& sum) { return sum + a * b; }
  static T two_products(const T& a1, const T& b1, const T& a2, const T& b2, const T& sum) {
    return sum + (a1 * b1 + a2 * b2);
  }
};

// (8)-(14): what bond i -> j adds to the force and torque on i. kd = g K_dev, the deviatoric
// bond stiffness with its pair factor; hyd = (sig_m_i + sig_m_j) H / |r|^2, the hydrostatic
// force per unit of the bond vector r (r_ij, or r0_ij for small kinematics).
//   F_i += kd u_ij + hyd r,   tau_i += 1/2 kd (r x u_ij)
template <class T>
inline void add_bond_force(const BondKinematics<T>& b, const T& kd, const T& hyd, BondForce<T>& sum) {
  using A = Accumulate<T>;
  sum.x = A::two_products(kd, b.ux, hyd, b.rx, sum.x);
  sum.y = A::two_products(kd, b.uy, hyd, b.ry, sum.y);
  sum.torque = A::product(T(0.5) * kd, shear_times_length(b), sum.torque);
}

}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
