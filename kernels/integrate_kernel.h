// Symplectic Euler (15)-(16) with optional viscous damping, over particles [begin, end):
//   v += dt (a - c v),  r += dt v,  omega += dt (alpha - c omega),  theta += dt omega
// The damping term is taken half at the old and half at the new velocity, which keeps the
// step stable for any c >= 0. Fixed dofs keep zero velocity. Scalar reference and xsimd twin.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/kernel_views.h"
#include "kernels/simd_ops.h"

namespace mpstopo::kernels {

inline namespace MPSTOPO_KERNEL_ABI {
namespace scalar {

template <class Real>
void integrate(const IntegrateView<Real>& s, const IntegrateConstants<Real>& c, std::size_t begin,
               std::size_t end) {
  const Real keep = (Real(1) - Real(0.5) * c.damping * c.dt) / (Real(1) + Real(0.5) * c.damping * c.dt);
  const Real gain = c.dt / (Real(1) + Real(0.5) * c.damping * c.dt);
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint8_t f = s.flags[i];
    const Real mx = (f & 1) ? Real(0) : Real(1);
    const Real my = (f & 2) ? Real(0) : Real(1);
    const Real mt = (f & 4) ? Real(0) : Real(1);
    s.vx[i] = mx * (keep * s.vx[i] + gain * c.inv_mass * (s.fx[i] + c.load_scale * s.load_x[i]));
    s.vy[i] = my * (keep * s.vy[i] + gain * c.inv_mass * (s.fy[i] + c.load_scale * s.load_y[i]));
    s.omega[i] = mt * (keep * s.omega[i] + gain * c.inv_inertia * s.torque[i]);
    s.ux[i] += c.dt * s.vx[i];
    s.uy[i] += c.dt * s.vy[i];
    s.theta[i] += c.dt * s.omega[i];
  }
}

}  // namespace scalar

namespace simd {

template <class Real>
void integrate(const IntegrateView<Real>& s, const IntegrateConstants<Real>& c, std::size_t begin,
               std::size_t end) {
  constexpr std::size_t W = lanes<Real>;
  const Real keep_s = (Real(1) - Real(0.5) * c.damping * c.dt) / (Real(1) + Real(0.5) * c.damping * c.dt);
  const Batch<Real> keep(keep_s), dt(c.dt), scale(c.load_scale);
  const Batch<Real> gain_m(c.dt / (Real(1) + Real(0.5) * c.damping * c.dt) * c.inv_mass);
  const Batch<Real> gain_i(c.dt / (Real(1) + Real(0.5) * c.damping * c.dt) * c.inv_inertia);
  std::size_t i = begin;
  alignas(Arch::alignment()) Real mx[W], my[W], mt[W];
  for (; i + W <= end; i += W) {
    Batch<Real> vx =
        xsimd::fma(keep, load(s.vx + i), gain_m * xsimd::fma(scale, load(s.load_x + i), load(s.fx + i)));
    Batch<Real> vy =
        xsimd::fma(keep, load(s.vy + i), gain_m * xsimd::fma(scale, load(s.load_y + i), load(s.fy + i)));
    Batch<Real> w = xsimd::fma(keep, load(s.omega + i), gain_i * load(s.torque + i));
    // The fixed-dof masks, W flag bytes widened to lanes, only for batches with a fixed dof.
    std::uint8_t any = 0;
    for (std::size_t l = 0; l < W; ++l) any |= s.flags[i + l];
    if (any & 7) {
      for (std::size_t l = 0; l < W; ++l) {
        const std::uint8_t f = s.flags[i + l];
        mx[l] = (f & 1) ? Real(0) : Real(1);
        my[l] = (f & 2) ? Real(0) : Real(1);
        mt[l] = (f & 4) ? Real(0) : Real(1);
      }
      vx = vx * Batch<Real>::load_aligned(mx);
      vy = vy * Batch<Real>::load_aligned(my);
      w = w * Batch<Real>::load_aligned(mt);
    }
    store(s.vx + i, vx);
    store(s.vy + i, vy);
    store(s.omega + i, w);
    store(s.ux + i, xsimd::fma(dt, vx, load(s.ux + i)));
    store(s.uy + i, xsimd::fma(dt, vy, load(s.uy + i)));
    store(s.theta + i, xsimd::fma(dt, w, load(s.theta + i)));
  }
  scalar::integrate(s, c, i, end);
}

}  // namespace simd
}  // namespace MPSTOPO_KERNEL_ABI

}  // namespace mpstopo::kernels
