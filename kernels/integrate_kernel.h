// Symplectic Euler (15)-(16) with optional viscous damping, over particles [begin, end):
//   v += dt (a - c v),  r += dt v,  omega += dt (alpha - c omega),  theta += dt omega
// The damping term is taken half at the old and half at the new velocity, which keeps the
// step stable for any c >= 0. Fixed dofs keep zero velocity. A plain loop: with -O3 the
// compiler vectorises it, and it is memory bound.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mpstopo::kernels {

template <class Real>
struct IntegrateView {
  Real *ux, *uy, *theta, *vx, *vy, *omega;
  const Real *fx, *fy, *torque, *load_x, *load_y;
  const std::uint8_t* flags;  // bit 0, 1, 2: x, y, rotation fixed
};

template <class Real>
struct IntegrateConstants {
  Real dt;
  Real inv_mass, inv_inertia;
  Real load_scale;  // multiplies the external load
  Real damping;     // c, 1/s
};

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

}  // namespace mpstopo::kernels
