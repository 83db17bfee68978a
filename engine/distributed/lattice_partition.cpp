#include "engine/distributed/lattice_partition.h"

#include <algorithm>

#include "engine/distributed/petsc_check.h"

namespace mpstopo::distributed {

LatticePartition::LatticePartition(MPI_Comm comm, int dimension, const LatticeCell& cell_min,
                                   const LatticeCell& cell_max, int dofs, int stencil) {
  const PetscInt width = cell_max.i - cell_min.i + 1, height = cell_max.j - cell_min.j + 1,
                 depth = dimension == 3 ? cell_max.k - cell_min.k + 1 : 1;
  if (dimension == 3)
    MPSTOPO_PETSC(DMDACreate3d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX,
                               width, height, depth, PETSC_DECIDE, PETSC_DECIDE, PETSC_DECIDE, dofs, stencil,
                               nullptr, nullptr, nullptr, &dm_));
  else
    MPSTOPO_PETSC(DMDACreate2d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, width, height,
                               PETSC_DECIDE, PETSC_DECIDE, dofs, stencil, nullptr, nullptr, &dm_));
  MPSTOPO_PETSC(DMSetFromOptions(dm_));
  MPSTOPO_PETSC(DMSetUp(dm_));
  PetscInt xs, ys, zs, xm, ym, zm;
  MPSTOPO_PETSC(DMDAGetCorners(dm_, &xs, &ys, &zs, &xm, &ym, &zm));
  owned_min_ = {int(cell_min.i + xs), int(cell_min.j + ys), int(cell_min.k + (dimension == 3 ? zs : 0))};
  owned_max_ = {int(owned_min_.i + xm), int(owned_min_.j + ym),
                int(owned_min_.k + (dimension == 3 ? zm : 1))};
  owned_nodes_ = xm * ym * (dimension == 3 ? zm : 1);

  PetscInt m, n, p;
  MPSTOPO_PETSC(DMDAGetInfo(dm_, nullptr, nullptr, nullptr, nullptr, &m, &n, &p, nullptr, nullptr, nullptr,
                            nullptr, nullptr, nullptr));
  const PetscInt *lx, *ly, *lz;
  MPSTOPO_PETSC(DMDAGetOwnershipRanges(dm_, &lx, &ly, &lz));
  const PetscInt counts[3] = {m, n, dimension == 3 ? p : 1};
  const PetscInt* sizes[3] = {lx, ly, dimension == 3 ? lz : nullptr};
  const int first[3] = {cell_min.i, cell_min.j, cell_min.k};
  for (int axis = 0; axis < 3; ++axis) {
    cuts_[std::size_t(axis)] = {first[axis]};
    for (PetscInt r = 0; r < counts[axis]; ++r)
      cuts_[std::size_t(axis)].push_back(cuts_[std::size_t(axis)].back() +
                                         int(sizes[axis] ? sizes[axis][r] : 1));
  }
  // PETSc numbers the ranks x fastest and each rank's nodes after those of the ranks before it.
  rank_first_node_.assign(std::size_t(m * n * counts[2]) + 1, 0);
  for (PetscInt rk = 0; rk < counts[2]; ++rk)
    for (PetscInt rj = 0; rj < n; ++rj)
      for (PetscInt ri = 0; ri < m; ++ri) {
        const PetscInt r = (rk * n + rj) * m + ri;
        rank_first_node_[std::size_t(r) + 1] =
            rank_first_node_[std::size_t(r)] + lx[ri] * ly[rj] * (dimension == 3 ? lz[rk] : 1);
      }
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  first_node_ = rank_first_node_[std::size_t(rank)];
}

LatticePartition::~LatticePartition() {
  if (dm_) DMDestroy(&dm_);
}

void LatticePartition::columns_of(const LatticeCell& c, PetscInt column[3]) const {
  const int cell[3] = {c.i, c.j, c.k};
  for (int axis = 0; axis < 3; ++axis) {
    const auto& cuts = cuts_[std::size_t(axis)];
    column[axis] = PetscInt(std::upper_bound(cuts.begin(), cuts.end(), cell[axis]) - cuts.begin()) - 1;
  }
}

PetscInt LatticePartition::node(const LatticeCell& c) const {
  PetscInt column[3];
  columns_of(c, column);
  const int cell[3] = {c.i, c.j, c.k};
  PetscInt offset[3], width[3];
  for (int axis = 0; axis < 3; ++axis) {
    const auto& cuts = cuts_[std::size_t(axis)];
    offset[axis] = cell[axis] - cuts[std::size_t(column[axis])];
    width[axis] = cuts[std::size_t(column[axis]) + 1] - cuts[std::size_t(column[axis])];
  }
  const PetscInt m = PetscInt(cuts_[0].size()) - 1, n = PetscInt(cuts_[1].size()) - 1;
  const PetscInt rank = (column[2] * n + column[1]) * m + column[0];
  return rank_first_node_[std::size_t(rank)] + (offset[2] * width[1] + offset[1]) * width[0] + offset[0];
}

LatticeCell LatticePartition::owned_cell(PetscInt offset) const {
  const PetscInt wi = owned_max_.i - owned_min_.i, wj = owned_max_.j - owned_min_.j;
  return {int(owned_min_.i + offset % wi), int(owned_min_.j + (offset / wi) % wj),
          int(owned_min_.k + offset / (wi * wj))};
}

}  // namespace mpstopo::distributed
