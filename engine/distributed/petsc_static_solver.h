// The static solve of engine/solve/static_solver.h on PETSc, across the ranks of a communicator:
// the lattice cut into boxes by a DMDA (engine/distributed/lattice_partition.h), each rank's
// particles with a halo evaluated by the engine's own force kernels, the tangent of the ranks'
// rows assembled into one PETSc matrix, and PETSc's SNES (Newton with line search; for small
// kinematics one linear solve) with KSP and a preconditioner from the options database.
//
// The unknowns are scaled so that PETSc's norms are the engine's (engine/model/residual.h): a
// rotation enters as l0 times itself and its equation, a torque, divided by l0. The matrix stays
// symmetric for small kinematics (conjugate gradients), and a relative tolerance of PETSc is the
// engine's tolerance.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <optional>
#include <vector>

#include "engine/model/body.h"
#include "engine/solve/static_solver.h"

namespace mpstopo::distributed {

class LatticePartition;

// What a rank learns of a solve besides its result.
struct RankOutcome {
  // The indices of the body's particles this rank owns, ascending (all of them on rank 0, none on
  // the others, for a solve refused before the partition).
  std::vector<std::size_t> owned;
  // 2 / (1.02 omega_max) of the body, as stable_time_step (engine/solve/frequencies.h) estimates
  // it, by the same power iteration over the ranks; none for a refused solve.
  std::optional<double> stability_limit;
};

// Collective over comm. `body` is on rank 0 the whole reference body, its cells and conditions
// (build_body(scene, BodyBonds::none)), and on another rank the whole body too or only its part
// (below); its bond table is not read and need not be built: each rank builds the bonds of its box
// and halo. The solve starts from the body's state. On return rank 0's body holds the equilibrium of every
// particle, with its forces and stresses (von Mises included); on every other rank the body is
// that rank's own particles (its box and a halo, in the whole body's order) with the equilibrium,
// and the forces and stresses of those it owns. `owned` indexes the body as it is left. A solve
// refused before the partition leaves every body as it was. The result is the same on every
// rank.
//
// partition: the ranks' boxes (engine/distributed/lattice_partition.h) of the cells of the whole
// body, made beforehand, with every rank but rank 0 holding only its part of the body: the cells
// within rank_halo(reach) of its box (build_body_part), the whole body on rank 0. Without one,
// every rank's body must be the whole body, and the partition is made here from its cells.
template <class Real, int Dimension>
StaticResult solve_static_petsc(Body<Real, Dimension>& body, const StaticSettings& settings, MPI_Comm comm,
                                const LatticePartition* partition = nullptr, RankOutcome* outcome = nullptr);

// How many cells beyond its box a rank's body reaches, for a stencil of `reach` cells: three
// reaches, so that every row of an owned particle reads what the whole body has (its neighbours'
// state and hydrostatic stress, theirs in turn, and the pair factors of their bonds).
constexpr int rank_halo(int reach) { return 3 * reach; }

}  // namespace mpstopo::distributed
