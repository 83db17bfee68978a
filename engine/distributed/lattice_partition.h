// The lattice cut into the ranks' boxes by a PETSc DMDA over the bounding box of a body's cells:
// one node a cell, the lattice's unknowns a node (3 on the square lattice, 6 on the cubic), a box
// stencil of the bond reach. PETSc chooses the boxes; this answers where a cell's unknowns are in
// PETSc's global numbering (each rank's box numbered x fastest, the ranks one after the other).
// Cells that hold no particle (void, or outside the domain) are nodes too: they carry identity
// equations and no stiffness.
#pragma once

#include <petscdmda.h>

#include <array>
#include <vector>

#include "engine/model/lattice_index.h"

namespace mpstopo::distributed {

class LatticePartition {
 public:
  // cell_min, cell_max: the bounding box of the cells (inclusive); dofs: unknowns a node;
  // stencil: the DMDA's ghost width in cells.
  LatticePartition(MPI_Comm comm, int dimension, const LatticeCell& cell_min, const LatticeCell& cell_max,
                   int dofs, int stencil);
  ~LatticePartition();
  LatticePartition(const LatticePartition&) = delete;
  LatticePartition& operator=(const LatticePartition&) = delete;

  DM dm() const { return dm_; }
  // This rank's box of cells, [owned_min, owned_max) in lattice cells.
  const LatticeCell& owned_min() const { return owned_min_; }
  const LatticeCell& owned_max() const { return owned_max_; }
  bool owns(const LatticeCell& c) const {
    return c.i >= owned_min_.i && c.i < owned_max_.i && c.j >= owned_min_.j && c.j < owned_max_.j &&
           c.k >= owned_min_.k && c.k < owned_max_.k;
  }
  // Nodes of this rank's box, and the global index of its first.
  PetscInt owned_nodes() const { return owned_nodes_; }
  PetscInt first_node() const { return first_node_; }
  // The global node of a cell inside the bounding box (any rank's).
  PetscInt node(const LatticeCell& c) const;
  // The position of an owned cell in this rank's box, 0 .. owned_nodes() - 1.
  PetscInt owned_offset(const LatticeCell& c) const {
    const PetscInt wi = owned_max_.i - owned_min_.i, wj = owned_max_.j - owned_min_.j;
    return (PetscInt(c.k - owned_min_.k) * wj + (c.j - owned_min_.j)) * wi + (c.i - owned_min_.i);
  }
  // The cell of an owned box position.
  LatticeCell owned_cell(PetscInt offset) const;
  // The first cell of each process column along an axis (columns + 1 entries, the last one past
  // the bounding box).
  const std::vector<int>& cuts(int axis) const { return cuts_[std::size_t(axis)]; }

 private:
  DM dm_ = nullptr;
  LatticeCell owned_min_, owned_max_;
  PetscInt owned_nodes_ = 0, first_node_ = 0;
  // Per axis, the first cell of each process column (size + 1 entries, in lattice cells).
  std::array<std::vector<int>, 3> cuts_;
  std::vector<PetscInt> rank_first_node_;  // by rank
  // The process column of a cell along each axis.
  void columns_of(const LatticeCell& c, PetscInt column[3]) const;
};

}  // namespace mpstopo::distributed
