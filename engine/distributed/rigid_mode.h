// The rigid motions of a lattice's particles in the distributed solve's scaled unknowns (a
// rotation's unknown is l0 times the angle): the modes of the aggregates of its preconditioner and
// the near-null spaces of PETSc's algebraic multigrid (the assembled tangent's, the coarse
// matrix's).
#pragma once

#include <petscmat.h>

#include <algorithm>

#include "engine/distributed/petsc_check.h"
#include "engine/model/particles.h"

namespace mpstopo::distributed {

// The value of rigid mode `mode` (translations first, then rotations about x, y, z; on the square
// lattice about z) at a particle `arm` from the centre, into out[0 .. unknowns).
template <int Dimension>
void rigid_mode(int mode, const double arm[3], double l0, double* out) {
  constexpr int unknowns = ParticleFlags<Dimension>::dofs;
  std::fill(out, out + unknowns, 0.0);
  const double x = arm[0], y = arm[1], z = arm[2];
  if (mode < Dimension) {
    out[mode] = 1;  // a translation
  } else if constexpr (Dimension == 3) {
    // About axis e: u = e x arm, the rotation's unknown l0.
    if (mode == 3) out[1] = -z, out[2] = y;
    if (mode == 4) out[0] = z, out[2] = -x;
    if (mode == 5) out[0] = -y, out[1] = x;
    out[mode] = l0;
  } else {
    out[0] = -y, out[1] = x, out[2] = l0;
  }
}

// The rigid modes `modes[0 .. count)`, orthonormalised (modified Gram-Schmidt), as the near-null
// space of m; the vectors are destroyed.
inline void set_near_null_space(Mat m, Vec* modes, int count) {
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < k; ++j) {
      PetscScalar dot;
      MPSTOPO_PETSC(VecDot(modes[k], modes[j], &dot));
      MPSTOPO_PETSC(VecAXPY(modes[k], -dot, modes[j]));
    }
    MPSTOPO_PETSC(VecNormalize(modes[k], nullptr));
  }
  MatNullSpace space;
  MPSTOPO_PETSC(MatNullSpaceCreate(PetscObjectComm(PetscObject(m)), PETSC_FALSE, count, modes, &space));
  MPSTOPO_PETSC(MatSetNearNullSpace(m, space));
  MatNullSpaceDestroy(&space);
  for (int k = 0; k < count; ++k) VecDestroy(&modes[k]);
}

}  // namespace mpstopo::distributed
