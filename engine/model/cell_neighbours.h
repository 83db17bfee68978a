// The bonds of a body read from its cells instead of its bond table: two particles are bonded
// when one's cell lies at an offset of the stencil from the other's, which is how
// BondTable::build pairs them, slot by slot in the same order. For the questions that need the
// bonds' pairs but not their factors (which particles hang together, how many bonds there are)
// on a body whose bond table is not built: the whole body of a distributed run, whose ranks build
// the bonds of their own boxes only (engine/io/static_backend.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/model/lattice_body.h"
#include "engine/model/lattice_index.h"

namespace mpstopo {

template <class B>
class CellNeighbours {
 public:
  // Indexes the body's cells (a dense grid over their bounding box, 4 bytes a cell, with a margin
  // of the stencil's reach so that a lookup past the edge answers "none").
  explicit CellNeighbours(const B& body) : body_(body) {
    Lattice<B>::build_index(body.particles, index_, body.stencil().reach());
  }

  // Calls f(q) for every particle q bonded to particle p, in the bond table's slot order.
  template <class F>
  void for_each(std::size_t p, F&& f) const {
    const LatticeStencil& stencil = body_.stencil();
    const LatticeCell c = cell_of(body_, p);
    for (int k = 0; k < stencil.size(); ++k) {
      const LatticeOffset o = stencil.offset(k);
      const std::int32_t q = Lattice<B>::find(index_, {c.i + o.di, c.j + o.dj, c.k + o.dk});
      if (q >= 0) f(std::size_t(q));
    }
  }

  // The number of bonds (each pair once), as body.bonds.count() gives it once the bonds are built.
  std::size_t bond_count() const {
    std::size_t directed = 0;
    for (std::size_t p = 0; p < body_.size(); ++p) for_each(p, [&](std::size_t) { ++directed; });
    return directed / 2;
  }

 private:
  const B& body_;
  LatticeIndex index_;
};

}  // namespace mpstopo
