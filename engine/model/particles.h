// Particle data as struct-of-arrays columns. Every column is visited by for_each_column, so
// resizing, compaction and growth cannot forget one (the lesson of LAMMPS' grow/copy callbacks).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>
#include <xsimd/memory/xsimd_aligned_allocator.hpp>

namespace mpstopo {

template <class T>
using Column = std::vector<T, xsimd::aligned_allocator<T, 64>>;

// Per-particle flags.
enum ParticleFlag : std::uint8_t {
  fixed_x = 1 << 0,
  fixed_y = 1 << 1,
  fixed_rotation = 1 << 2,
  loaded = 1 << 3,
  frozen = 1 << 4,  // never removed by the optimiser
};

template <class Real>
struct Particles {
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

  std::size_t size() const { return i.size(); }

  template <class F>
  void for_each_column(F&& f) {
    visit_columns(*this, f);
  }
  template <class F>
  void for_each_column(F&& f) const {
    visit_columns(*this, f);
  }

  // Every column to n particles, with no spare capacity: the largest bodies fill the memory.
  void resize(std::size_t n) {
    for_each_column([n](auto& column) {
      column.resize(n);
      column.shrink_to_fit();
    });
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

  bool is_fixed(std::size_t p, int dof) const { return flags[p] & (1u << dof); }

 private:
  // The one list of every column, for both constnesses.
  template <class Self, class F>
  static void visit_columns(Self& s, F& f) {
    f(s.i), f(s.j), f(s.flags);
    f(s.ux), f(s.uy), f(s.theta), f(s.vx), f(s.vy), f(s.omega);
    f(s.fx), f(s.fy), f(s.torque), f(s.sigma_m), f(s.von_mises);
    f(s.load_x), f(s.load_y), f(s.half_sin), f(s.half_vers), f(s.birth_stage);
  }
};

}  // namespace mpstopo
