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
#include <vector>

#include "engine/model/body.h"
#include "engine/solve/static_solver.h"

namespace mpstopo::distributed {

// Collective over comm. `body` is the whole reference body on every rank, as every rank builds it
// from the scene; the solve starts from its state. On return the state of the equilibrium is in
// the body of every rank, with its forces and stresses evaluated, and `owned` (if given) holds the
// indices of the body's particles this rank owns, ascending. The result is the same on every rank.
template <class Real, int Dimension>
StaticResult solve_static_petsc(Body<Real, Dimension>& body, const StaticSettings& settings, MPI_Comm comm,
                                std::vector<std::size_t>* owned = nullptr);

}  // namespace mpstopo::distributed
