// A body of either lattice as the code written once for both sees it (the optimiser's rule,
// compaction, clean-up and design domain): its cells, what its flags mean, its index and the
// columns of its state. Body (the square lattice) and Body3 (the cubic lattice) each give one.
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/model/body.h"
#include "engine/model/body_3d.h"
#include "engine/model/lattice_cell.h"

namespace mpstopo {

template <class B>
struct Lattice;

template <class Real>
struct Lattice<Body<Real>> {
  static constexpr int dimension = 2;
  using Particles = mpstopo::Particles<Real>;
  static constexpr std::uint8_t support_flags = fixed_x | fixed_y | fixed_rotation;
  static constexpr std::uint8_t loaded_flag = loaded, frozen_flag = frozen;
  static LatticeCell cell(const Particles& p, std::size_t q) { return {p.i[q], p.j[q], 0}; }
  static std::int32_t find(const LatticeIndex& index, const LatticeCell& c) {
    return c.k == 0 ? index.find(c.i, c.j) : -1;
  }
  static void place(Particles& p, std::size_t q, const LatticeCell& c) { p.i[q] = c.i, p.j[q] = c.j; }
  static void build_index(const Particles& p, LatticeIndex& index, int margin) {
    index.build(p.i.data(), p.j.data(), p.size(), margin);
  }
  // The columns of the state a static solve starts from: displacement and rotation.
  template <class F>
  static void for_each_state_column(Particles& p, F&& f) {
    f(p.ux), f(p.uy), f(p.theta);
  }
  static constexpr int state_columns = 3;
};

template <class Real>
struct Lattice<Body3<Real>> {
  static constexpr int dimension = 3;
  using Particles = Particles3<Real>;
  static constexpr std::uint8_t support_flags = fixed_dof_3d;
  static constexpr std::uint8_t loaded_flag = loaded_3d, frozen_flag = frozen_3d;
  static LatticeCell cell(const Particles& p, std::size_t q) { return {p.i[q], p.j[q], p.k[q]}; }
  static std::int32_t find(const LatticeIndex& index, const LatticeCell& c) {
    return index.find(c.i, c.j, c.k);
  }
  static void place(Particles& p, std::size_t q, const LatticeCell& c) {
    p.i[q] = c.i, p.j[q] = c.j, p.k[q] = c.k;
  }
  static void build_index(const Particles& p, LatticeIndex& index, int margin) {
    index.build(p.i.data(), p.j.data(), p.k.data(), p.size(), margin);
  }
  template <class F>
  static void for_each_state_column(Particles& p, F&& f) {
    f(p.ux), f(p.uy), f(p.uz), f(p.tx), f(p.ty), f(p.tz);
  }
  static constexpr int state_columns = 6;
};

// The body of a lattice by its dimension: Body on the square lattice, Body3 on the cubic one.
template <class Real, int Dimension>
struct LatticeBodyOf {
  using type = Body<Real>;
};
template <class Real>
struct LatticeBodyOf<Real, 3> {
  using type = Body3<Real>;
};
template <class Real, int Dimension>
using LatticeBody = typename LatticeBodyOf<Real, Dimension>::type;

template <class B>
LatticeCell cell_of(const B& body, std::size_t q) {
  return Lattice<B>::cell(body.particles, q);
}
template <class B>
std::int32_t find_cell(const B& body, const LatticeCell& c) {
  return Lattice<B>::find(body.index, c);
}
template <class B>
bool is_supported(const B& body, std::size_t q) {
  return (body.particles.flags[q] & Lattice<B>::support_flags) != 0;
}

}  // namespace mpstopo
