// Symplectic Euler (15)-(16) on the cubic lattice with optional viscous damping, over particles
// [begin, end): kernels/integrate_kernel.h with vectors, and a rotation update that is right in 3D.
//   v += dt (a - c v),  u += dt v,  omega += dt (alpha - c omega)
//   finite kinematics: q <- exp(dt omega) q, the exponential map of the step's rotation (omega the
//     spatial angular velocity; the inertia m l0^2 / 6 of a cube is the same about every axis, so
//     Euler's equations have no gyroscopic term), renormalised;
//   small kinematics: theta += dt omega.
// The damping term is taken half at the old and half at the new velocity, as in 2D. Fixed unknowns
// keep zero velocity. Scalar reference and xsimd twin.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/bond_model.h"
#include "kernels/force_kernels_simd.h"
#include "kernels/integrate_kernel.h"

namespace mpstopo::kernels {

inline namespace MPSTOPO_KERNEL_ABI {

// The quaternion product dq q, renormalised: the rotation q followed by dq.
template <class T>
inline Quaternion<T> turn(const Quaternion<T>& dq, const Quaternion<T>& q) {
  using std::sqrt;
  Quaternion<T> r;
  r.w = dq.w * q.w - (dq.x * q.x + dq.y * q.y + dq.z * q.z);
  r.x = dq.w * q.x + q.w * dq.x + (dq.y * q.z - dq.z * q.y);
  r.y = dq.w * q.y + q.w * dq.y + (dq.z * q.x - dq.x * q.z);
  r.z = dq.w * q.z + q.w * dq.z + (dq.x * q.y - dq.y * q.x);
  const T inv = T(1) / sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
  return {r.w * inv, r.x * inv, r.y * inv, r.z * inv};
}

namespace scalar {

template <Kinematics K, class Real>
void integrate3(const IntegrateView3<Real>& s, const IntegrateConstants<Real>& c, std::size_t begin,
                std::size_t end) {
  const Real keep = (Real(1) - Real(0.5) * c.damping * c.dt) / (Real(1) + Real(0.5) * c.damping * c.dt);
  const Real gain = c.dt / (Real(1) + Real(0.5) * c.damping * c.dt);
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint8_t f = s.flags[i];
    const auto free = [f](int d) { return (f >> d) & 1 ? Real(0) : Real(1); };
    s.vx[i] = free(0) * (keep * s.vx[i] + gain * c.inv_mass * (s.fx[i] + c.load_scale * s.load_x[i]));
    s.vy[i] = free(1) * (keep * s.vy[i] + gain * c.inv_mass * (s.fy[i] + c.load_scale * s.load_y[i]));
    s.vz[i] = free(2) * (keep * s.vz[i] + gain * c.inv_mass * (s.fz[i] + c.load_scale * s.load_z[i]));
    s.wx[i] = free(3) * (keep * s.wx[i] + gain * c.inv_inertia * s.mx[i]);
    s.wy[i] = free(4) * (keep * s.wy[i] + gain * c.inv_inertia * s.my[i]);
    s.wz[i] = free(5) * (keep * s.wz[i] + gain * c.inv_inertia * s.mz[i]);
    s.ux[i] += c.dt * s.vx[i];
    s.uy[i] += c.dt * s.vy[i];
    s.uz[i] += c.dt * s.vz[i];
    if constexpr (K == Kinematics::finite) {
      const Quaternion<Real> q = turn(quaternion_of(c.dt * s.wx[i], c.dt * s.wy[i], c.dt * s.wz[i]),
                                      {s.qw[i], s.qx[i], s.qy[i], s.qz[i]});
      s.qw[i] = q.w, s.qx[i] = q.x, s.qy[i] = q.y, s.qz[i] = q.z;
    } else {
      s.tx[i] += c.dt * s.wx[i];
      s.ty[i] += c.dt * s.wy[i];
      s.tz[i] += c.dt * s.wz[i];
    }
  }
}

}  // namespace scalar

namespace simd {

template <Kinematics K, class Real>
void integrate3(const IntegrateView3<Real>& s, const IntegrateConstants<Real>& c, std::size_t begin,
                std::size_t end) {
  using B = Batch<Real>;
  constexpr std::size_t W = lanes<Real>;
  const Real damp = Real(0.5) * c.damping * c.dt;
  const B keep((Real(1) - damp) / (Real(1) + damp)), dt(c.dt), scale(c.load_scale);
  const B gain_m(c.dt / (Real(1) + damp) * c.inv_mass), gain_i(c.dt / (Real(1) + damp) * c.inv_inertia);
  alignas(Arch::alignment()) Real mask[6][W];
  std::size_t i = begin;
  for (; i + W <= end; i += W) {
    B v[3] = {
        xsimd::fma(keep, load(s.vx + i), gain_m * xsimd::fma(scale, load(s.load_x + i), load(s.fx + i))),
        xsimd::fma(keep, load(s.vy + i), gain_m * xsimd::fma(scale, load(s.load_y + i), load(s.fy + i))),
        xsimd::fma(keep, load(s.vz + i), gain_m * xsimd::fma(scale, load(s.load_z + i), load(s.fz + i)))};
    B w[3] = {xsimd::fma(keep, load(s.wx + i), gain_i * load(s.mx + i)),
              xsimd::fma(keep, load(s.wy + i), gain_i * load(s.my + i)),
              xsimd::fma(keep, load(s.wz + i), gain_i * load(s.mz + i))};
    std::uint8_t any = 0;
    for (std::size_t l = 0; l < W; ++l) any |= s.flags[i + l];
    if (any & 0x3f) {
      for (std::size_t l = 0; l < W; ++l)
        for (int d = 0; d < 6; ++d) mask[d][l] = (s.flags[i + l] >> d) & 1 ? Real(0) : Real(1);
      for (int d = 0; d < 3; ++d) {
        v[d] = v[d] * B::load_aligned(mask[d]);
        w[d] = w[d] * B::load_aligned(mask[3 + d]);
      }
    }
    store(s.vx + i, v[0]), store(s.vy + i, v[1]), store(s.vz + i, v[2]);
    store(s.wx + i, w[0]), store(s.wy + i, w[1]), store(s.wz + i, w[2]);
    store(s.ux + i, xsimd::fma(dt, v[0], load(s.ux + i)));
    store(s.uy + i, xsimd::fma(dt, v[1], load(s.uy + i)));
    store(s.uz + i, xsimd::fma(dt, v[2], load(s.uz + i)));
    if constexpr (K == Kinematics::finite) {
      const Quaternion<B> q =
          turn(quaternion_of<Real>(dt * w[0], dt * w[1], dt * w[2]),
               Quaternion<B>{load(s.qw + i), load(s.qx + i), load(s.qy + i), load(s.qz + i)});
      store(s.qw + i, q.w), store(s.qx + i, q.x), store(s.qy + i, q.y), store(s.qz + i, q.z);
    } else {
      store(s.tx + i, xsimd::fma(dt, w[0], load(s.tx + i)));
      store(s.ty + i, xsimd::fma(dt, w[1], load(s.ty + i)));
      store(s.tz + i, xsimd::fma(dt, w[2], load(s.tz + i)));
    }
  }
  scalar::integrate3<K>(s, c, i, end);
}

}  // namespace simd
}  // namespace MPSTOPO_KERNEL_ABI

}  // namespace mpstopo::kernels
