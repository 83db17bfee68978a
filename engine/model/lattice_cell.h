// A cell of the square or cubic lattice: (i, j) or (i, j, k), k = 0 on the square lattice.
#pragma once

namespace mpstopo {

struct LatticeCell {
  int i = 0, j = 0, k = 0;
  bool operator==(const LatticeCell&) const = default;
  // Row-major: by k, then j, then i (the order in which Body::fill places particles).
  bool operator<(const LatticeCell& o) const { return k != o.k ? k < o.k : j != o.j ? j < o.j : i < o.i; }
};

}  // namespace mpstopo
