// Particle data as struct-of-arrays columns, on the square (Dimension 2) or the cubic (3) lattice.
// Every column is visited by for_each_column, so resizing, compaction and growth cannot forget
// one (the lesson of LAMMPS' grow/copy callbacks); what a lattice adds is its own list of columns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>
#include <xsimd/memory/xsimd_aligned_allocator.hpp>

namespace mpstopo {

template <class T>
using Column = std::vector<T, xsimd::aligned_allocator<T, 64>>;

// A particle's flags on a lattice of `dofs` unknowns a particle (3 on the square lattice: ux, uy,
// theta; 6 on the cubic one: ux, uy, uz and the rotation vector's x, y, z): bit d holds unknown d
// at zero, the next bit marks a loaded particle and the one after a frozen one (never removed by
// the optimiser). One formula for both lattices, so code written once reads either's flags.
template <int Dimension>
struct ParticleFlags {
  static constexpr int dofs = Dimension == 2 ? 3 : 6;
  static constexpr std::uint8_t fixed(int dof) { return std::uint8_t(1u << dof); }
  static constexpr std::uint8_t support = std::uint8_t((1u << dofs) - 1);  // every unknown held
  static constexpr std::uint8_t loaded = std::uint8_t(1u << dofs);
  static constexpr std::uint8_t frozen = std::uint8_t(1u << (dofs + 1));
};

// The square lattice's flags by the names of its unknowns.
enum ParticleFlag : std::uint8_t {
  fixed_x = ParticleFlags<2>::fixed(0),
  fixed_y = ParticleFlags<2>::fixed(1),
  fixed_rotation = ParticleFlags<2>::fixed(2),
  loaded = ParticleFlags<2>::loaded,
  frozen = ParticleFlags<2>::frozen,
};

// What the particles of either lattice do with their columns, written once: Columns lists them
// (visit_columns) and names its lattice cell columns i, j (and k).
template <class Columns, int Dimension>
struct ParticleColumns {
  static constexpr int dimension = Dimension;
  using Flags = ParticleFlags<Dimension>;

  std::size_t size() const { return self().i.size(); }

  template <class F>
  void for_each_column(F&& f) {
    Columns::visit_columns(self(), f);
  }
  template <class F>
  void for_each_column(F&& f) const {
    Columns::visit_columns(self(), f);
  }

  // Every column to n particles, with no spare capacity: the largest bodies fill the memory. New
  // particles are at rest (Columns::rest sets what rest is besides zero).
  void resize(std::size_t n) {
    const std::size_t old = size();
    for_each_column([n](auto& column) {
      column.resize(n);
      column.shrink_to_fit();
    });
    for (std::size_t p = old; p < n; ++p) self().rest(p);
  }

  // Keeps the particles whose keep[p] is true, in order; returns old -> new index (-1 for a
  // removed particle).
  std::vector<std::int32_t> compact(const std::vector<bool>& keep) {
    std::vector<std::int32_t> old_to_new(size(), -1);
    std::size_t n = 0;
    for (std::size_t p = 0; p < size(); ++p)
      if (keep[p]) old_to_new[p] = std::int32_t(n++);
    for_each_column([&](auto& column) {
      std::size_t out = 0;
      for (std::size_t p = 0; p < column.size(); ++p)
        if (keep[p]) column[out++] = column[p];
      column.resize(n);
    });
    return old_to_new;
  }

  bool is_fixed(std::size_t p, int dof) const { return self().flags[p] & Flags::fixed(dof); }

 private:
  Columns& self() { return static_cast<Columns&>(*this); }
  const Columns& self() const { return static_cast<const Columns&>(*this); }
};

template <class Real, int Dimension>
struct Particles;

template <class Real>
struct Particles<Real, 2> : ParticleColumns<Particles<Real, 2>, 2> {
  // Lattice cell (i, j): the particle sits at ((i + 1/2) l0, (j + 1/2) l0) in the reference
  // configuration, so the reference position is not stored.
  Column<std::int32_t> i, j;
  Column<std::uint8_t> flags;
  // State: displacement from the reference position, rotation, and their rates.
  Column<Real> ux, uy, theta, vx, vy, omega;
  // Internal force and torque of the last evaluation, and the stresses it found.
  Column<Real> fx, fy, torque, sigma_m, von_mises;
  // External dead load, N.
  Column<Real> load_x, load_y;
  // Scratch of the finite kinematics: sin(theta/2) and 1 - cos(theta/2).
  Column<Real> half_sin, half_vers;
  // The optimisation stage whose design first held the particle (0: the initial design), so the
  // result files can show where material grew.
  Column<std::int32_t> birth_stage;

  // The one list of every column, for both constnesses.
  template <class Self, class F>
  static void visit_columns(Self& s, F& f) {
    f(s.i), f(s.j), f(s.flags);
    f(s.ux), f(s.uy), f(s.theta), f(s.vx), f(s.vy), f(s.omega);
    f(s.fx), f(s.fy), f(s.torque), f(s.sigma_m), f(s.von_mises);
    f(s.load_x), f(s.load_y), f(s.half_sin), f(s.half_vers), f(s.birth_stage);
  }
  void rest(std::size_t) {}  // every column zero
};

template <class Real>
struct Particles<Real, 3> : ParticleColumns<Particles<Real, 3>, 3> {
  // Cell (i, j, k): the particle sits at ((i + 1/2) l0, (j + 1/2) l0, (k + 1/2) l0) in the
  // reference configuration.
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

  template <class Self, class F>
  static void visit_columns(Self& s, F& f) {
    f(s.i), f(s.j), f(s.k), f(s.flags);
    f(s.ux), f(s.uy), f(s.uz), f(s.tx), f(s.ty), f(s.tz), f(s.vx), f(s.vy), f(s.vz), f(s.wx), f(s.wy),
        f(s.wz);
    f(s.fx), f(s.fy), f(s.fz), f(s.mx), f(s.my), f(s.mz), f(s.sigma_m), f(s.von_mises);
    f(s.load_x), f(s.load_y), f(s.load_z), f(s.qw), f(s.qx), f(s.qy), f(s.qz), f(s.birth_stage);
  }
  void rest(std::size_t p) { qw[p] = 1; }  // the identity rotation
};

}  // namespace mpstopo
