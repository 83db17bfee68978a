// The MPS elastic bond model of docs/MODEL.md sections 1-2 on the cubic lattice, one bond at a
// time: the 3D form of kernels/bond_model.h, generic over the value type T in the same way (the
// scalar and SIMD kernels, and the tangent's dual numbers, instantiate the same expressions).
//
// A particle's rotation is a rotation vector theta (axis times angle). For a bond i -> j with
// reference vector r0:
//
//   finite kinematics (objective):
//     u_ij = r_ij - R(qbar) r0,   qbar = the geodesic midpoint of the two particles' rotations,
//     the unit quaternion (q_i + q_j) / |q_i + q_j| with q = (cos(|theta|/2), sin(|theta|/2) n):
//     symmetric in i and j (so u_ji = -u_ij: action equals reaction), R(qbar) = R_i when the two
//     rotations are equal (any rigid rotation gives no strain), and for rotations about one axis
//     it is the rotation by (theta_i + theta_j) / 2, the 2D model's thetabar exactly;
//   small kinematics (its linearisation):
//     u_ij = (r_ij - r0) - thetabar x r0,   thetabar = (theta_i + theta_j) / 2, e_ij from r0.
//
// The rotation needs no trigonometry per bond: with q = q_i + q_j = (w, v) unnormalised,
//     R(qbar) r0 - r0 = (2 / q.q) (w (v x r0) + v x (v x r0)),
// computed from the small vector v directly, so u_ij keeps its relative accuracy for small
// strains in single precision (the reason the 2D model stores half-angle functions).
//
// Stresses and forces are those of 2D with vectors of three components:
//   F_i += g K_dev u_ij + hyd r,   tau_i += 1/2 g K_dev (r x u_ij)   (r x u: the shear part's moment)
// with the slot constants of kernels/kernel_views.h for d = 3 and V = l0^3.
#pragma once

#include <cmath>

#include "kernels/bond_model.h"

namespace mpstopo::kernels {

template <class T>
struct BondKinematics3 {
  T ux, uy, uz;  // u_ij, the relative displacement with the rotation removed
  T rx, ry, rz;  // bond vector used for directions: r_ij (finite) or r0_ij (small)
  T len2;        // |r|^2 of that vector
};

// Force and torque on particle i, summed over its bonds.
template <class T>
struct BondForce3 {
  T x{}, y{}, z{}, tx{}, ty{}, tz{};
};

// A particle's rotation as a unit quaternion (w, x, y, z).
template <class T>
struct Quaternion {
  T w, x, y, z;
};

inline namespace MPSTOPO_KERNEL_ABI {

// The unit quaternion of a rotation vector: (cos(a/2), sin(a/2)/a theta), a = |theta|. Both
// factors are even functions of a, taken from a^2 by their series below a = 0.2 (truncation
// error below 1e-16) and in closed form above, so that there is no 0/0 at rest and dual numbers
// get the exact derivative everywhere.
template <class T>
inline Quaternion<T> quaternion_of(const T& tx, const T& ty, const T& tz) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T a2 = tx * tx + ty * ty + tz * tz;
  T c, s;  // cos(a/2), sin(a/2)/a
  if (a2 < T(0.04)) {
    const T x2 = T(0.25) * a2;  // (a/2)^2
    c = T(1) - x2 * (T(1) / 2 - x2 * (T(1) / 24 - x2 * (T(1) / 720 - x2 * (T(1) / 40320))));
    s = T(0.5) * (T(1) - x2 * (T(1) / 6 - x2 * (T(1) / 120 - x2 * (T(1) / 5040 - x2 * (T(1) / 362880)))));
  } else {
    const T a = sqrt(a2);
    c = cos(T(0.5) * a);
    s = sin(T(0.5) * a) / a;
  }
  return {c, s * tx, s * ty, s * tz};
}

// The rotation vector of a unit quaternion, of angle in [0, pi] (q and -q are the same rotation):
// 2 atan2(|v|, w) v / |v|, by its series 2 v / w (1 + ...) where |v| is tiny.
template <class Real>
inline void rotation_vector_of(const Quaternion<Real>& q, Real& tx, Real& ty, Real& tz) {
  const Real sign = q.w < Real(0) ? Real(-1) : Real(1);
  const Real w = sign * q.w, x = sign * q.x, y = sign * q.y, z = sign * q.z;
  const Real s = std::sqrt(x * x + y * y + z * z);
  const Real factor =
      s < Real(1e-4) ? Real(2) / w * (Real(1) - s * s / (Real(3) * w * w)) : Real(2) * std::atan2(s, w) / s;
  tx = factor * x, ty = factor * y, tz = factor * z;
}

// u_ij for finite kinematics from the displacement difference and the two particles' quaternions.
template <class T, class C>
inline BondKinematics3<T> finite_bond(C r0x, C r0y, C r0z, T dux, T duy, T duz, const Quaternion<T>& qi,
                                      const Quaternion<T>& qj) {
  const T w = qi.w + qj.w, vx = qi.x + qj.x, vy = qi.y + qj.y, vz = qi.z + qj.z;
  const T scale = T(2) * inverse(w * w + vx * vx + vy * vy + vz * vz);
  // c = v x r0, d = v x c; R r0 - r0 = scale (w c + d).
  const T cx = vy * r0z - vz * r0y, cy = vz * r0x - vx * r0z, cz = vx * r0y - vy * r0x;
  const T dx = vy * cz - vz * cy, dy = vz * cx - vx * cz, dz = vx * cy - vy * cx;
  BondKinematics3<T> b;
  b.ux = dux - scale * (w * cx + dx);
  b.uy = duy - scale * (w * cy + dy);
  b.uz = duz - scale * (w * cz + dz);
  b.rx = r0x + dux;
  b.ry = r0y + duy;
  b.rz = r0z + duz;
  b.len2 = b.rx * b.rx + b.ry * b.ry + b.rz * b.rz;
  return b;
}

// u_ij for small kinematics from the displacement difference and thetabar.
template <class T, class C>
inline BondKinematics3<T> small_bond(C r0x, C r0y, C r0z, C len0_2, T dux, T duy, T duz, T tx, T ty, T tz) {
  BondKinematics3<T> b;
  b.ux = dux - (ty * r0z - tz * r0y);
  b.uy = duy - (tz * r0x - tx * r0z);
  b.uz = duz - (tx * r0y - ty * r0x);
  b.rx = T(r0x);
  b.ry = T(r0y);
  b.rz = T(r0z);
  b.len2 = T(len0_2);
  return b;
}

// (u . r): the normal stretch times the bond length.
template <class T>
inline T stretch_times_length(const BondKinematics3<T>& b) {
  return b.ux * b.rx + b.uy * b.ry + b.uz * b.rz;
}

// r x u = |r| e x u_t: the shear stretch's moment.
template <class T>
inline void shear_moment(const BondKinematics3<T>& b, T& mx, T& my, T& mz) {
  mx = b.ry * b.uz - b.rz * b.uy;
  my = b.rz * b.ux - b.rx * b.uz;
  mz = b.rx * b.uy - b.ry * b.ux;
}

// (8)-(14): what bond i -> j adds to the force and torque on i (kd and hyd as in 2D).
template <class T>
inline void add_bond_force(const BondKinematics3<T>& b, const T& kd, const T& hyd, BondForce3<T>& sum) {
  using A = Accumulate<T>;
  sum.x = A::two_products(kd, b.ux, hyd, b.rx, sum.x);
  sum.y = A::two_products(kd, b.uy, hyd, b.ry, sum.y);
  sum.z = A::two_products(kd, b.uz, hyd, b.rz, sum.z);
  T mx, my, mz;
  shear_moment(b, mx, my, mz);
  const T half_kd = T(0.5) * kd;
  sum.tx = A::product(half_kd, mx, sum.tx);
  sum.ty = A::product(half_kd, my, sum.ty);
  sum.tz = A::product(half_kd, mz, sum.tz);
}

// The von Mises stress of a bond's own stress state (docs/MODEL.md section 4): a normal stress
// sig_n along e and a shear stress tau_s across it give sqrt(sig_n^2 + 3 tau_s^2). scale is
// g (2 mu / |r0|) / |r|^2, so sig_n = (u . r) scale |r| and tau_s = |r x u| scale |r|; both
// squared carry |r|^2 = len2. For a bond in the xy plane this is the 2D invariant form of (18),
// sqrt(sx^2 + sy^2 + 3 ss^2), exactly.
template <class T>
inline T bond_von_mises(const BondKinematics3<T>& b, const T& scale) {
  using std::sqrt;
  const T stretch = stretch_times_length(b);
  T mx, my, mz;
  shear_moment(b, mx, my, mz);
  return scale * sqrt(b.len2 * (stretch * stretch + T(3) * (mx * mx + my * my + mz * mz)));
}

}  // namespace MPSTOPO_KERNEL_ABI
}  // namespace mpstopo::kernels
