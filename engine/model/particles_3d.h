// Particle data of the cubic lattice as struct-of-arrays columns: the 3D counterpart of
// engine/model/particles.h, with six unknowns a particle (displacement and rotation vector).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/model/particles.h"

namespace mpstopo {

// Per-particle flags of the cubic lattice: bit d fixes unknown d (0-2 ux, uy, uz; 3-5 the
// rotation vector's x, y, z).
enum ParticleFlag3 : std::uint8_t {
  fixed_dof_3d = 0x3f,  // all six
  loaded_3d = 1 << 6,
  frozen_3d = 1 << 7,
};

template <class Real>
struct Particles3 {
  // Cell (i, j, k): the particle sits at ((i + 1/2) l0, (j + 1/2) l0, (k + 1/2) l0) in the reference
  // configuration.
  Column<std::int32_t> i, j, k;
  Column<std::uint8_t> flags;
  // State: displacement, rotation vector, velocity, angular velocity.
  Column<Real> ux, uy, uz, tx, ty, tz, vx, vy, vz, wx, wy, wz;
  // Internal force and torque of the last evaluation, and the stresses it found.
  Column<Real> fx, fy, fz, mx, my, mz, sigma_m, von_mises;
  // External dead load, N.
  Column<Real> load_x, load_y, load_z;
  // The unit quaternion of the rotation (finite kinematics): the state of a dynamic run, scratch
  // of a static one (from the rotation vector before each evaluation).
  Column<Real> qw, qx, qy, qz;
  Column<std::int32_t> birth_stage;

  std::size_t size() const { return i.size(); }

  template <class F>
  void for_each_column(F&& f) {
    visit_columns(*this, f);
  }
  template <class F>
  void for_each_column(F&& f) const {
    visit_columns(*this, f);
  }

  // Every column to n particles (new particles at rest: identity quaternion), no spare capacity.
  void resize(std::size_t n) {
    const std::size_t old = size();
    for_each_column([n](auto& column) {
      column.resize(n);
      column.shrink_to_fit();
    });
    for (std::size_t p = old; p < n; ++p) qw[p] = 1;
  }

  bool is_fixed(std::size_t p, int dof) const { return flags[p] & (1u << dof); }

 private:
  template <class Self, class F>
  static void visit_columns(Self& s, F& f) {
    f(s.i), f(s.j), f(s.k), f(s.flags);
    f(s.ux), f(s.uy), f(s.uz), f(s.tx), f(s.ty), f(s.tz), f(s.vx), f(s.vy), f(s.vz), f(s.wx), f(s.wy),
        f(s.wz);
    f(s.fx), f(s.fy), f(s.fz), f(s.mx), f(s.my), f(s.mz), f(s.sigma_m), f(s.von_mises);
    f(s.load_x), f(s.load_y), f(s.load_z), f(s.qw), f(s.qx), f(s.qy), f(s.qz), f(s.birth_stage);
  }
};

}  // namespace mpstopo
