// A body of either lattice as the code written once for both sees it (the optimiser's rule,
// compaction, clean-up and design domain): its cells, what its flags mean, its index and the
// columns of its state.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "engine/model/body.h"
#include "engine/model/lattice_index.h"
#include "engine/model/state_columns.h"

namespace mpstopo {

template <class B>
struct Lattice;

template <class Real, int Dimension>
struct Lattice<Body<Real, Dimension>> {
  static constexpr int dimension = Dimension;
  using Particles = mpstopo::Particles<Real, Dimension>;
  using Flags = ParticleFlags<Dimension>;
  static constexpr std::uint8_t support_flags = Flags::support;
  static constexpr std::uint8_t loaded_flag = Flags::loaded, frozen_flag = Flags::frozen;
  static LatticeCell cell(const Particles& p, std::size_t q) {
    if constexpr (Dimension == 3)
      return {p.i[q], p.j[q], p.k[q]};
    else
      return {p.i[q], p.j[q], 0};
  }
  static std::int32_t find(const LatticeIndex& index, const LatticeCell& c) {
    if constexpr (Dimension == 3)
      return index.find(c.i, c.j, c.k);
    else
      return c.k == 0 ? index.find(c.i, c.j) : -1;
  }
  static void place(Particles& p, std::size_t q, const LatticeCell& c) {
    p.i[q] = c.i, p.j[q] = c.j;
    if constexpr (Dimension == 3) p.k[q] = c.k;
  }
  static void build_index(const Particles& p, LatticeIndex& index, int margin) {
    if constexpr (Dimension == 3)
      index.build(p.i.data(), p.j.data(), p.k.data(), p.size(), margin);
    else
      index.build(p.i.data(), p.j.data(), p.size(), margin);
  }
  // The columns of the state a static solve starts from: displacement and rotation.
  template <class F>
  static void for_each_state_column(Particles& p, F&& f) {
    for (Column<Real>* column : mpstopo::state_columns(p)) f(*column);
  }
  static constexpr int state_columns = Flags::dofs;
};

template <class B>
LatticeCell cell_of(const B& body, std::size_t q) {
  return Lattice<B>::cell(body.particles, q);
}
// The bounding box of the cells of the particles particle(0 .. count - 1) of a body, count > 0, lo
// and hi inclusive (k = 0 on the square lattice).
template <class B, class Particle>
void cell_bounds(const B& body, std::size_t count, Particle&& particle, LatticeCell& lo, LatticeCell& hi) {
  lo = hi = cell_of(body, particle(0));
  for (std::size_t c = 1; c < count; ++c) {
    const LatticeCell at = cell_of(body, particle(c));
    lo = {std::min(lo.i, at.i), std::min(lo.j, at.j), std::min(lo.k, at.k)};
    hi = {std::max(hi.i, at.i), std::max(hi.j, at.j), std::max(hi.k, at.k)};
  }
}
// The bounding box of a non-empty body's cells.
template <class B>
void cell_bounds(const B& body, LatticeCell& lo, LatticeCell& hi) {
  cell_bounds(
      body, body.size(), [](std::size_t q) { return q; }, lo, hi);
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
