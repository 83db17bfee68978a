// PETSc's error codes as the engine's exceptions, and back. PETSc prints its own trace of where a
// call failed; this names the call in the exception that ends the run.
#pragma once

#include <petscsys.h>

#include <stdexcept>
#include <string>

namespace mpstopo::distributed {

inline void petsc_check(PetscErrorCode code, const char* call) {
  if (code != 0)
    throw std::runtime_error(std::string("PETSc: ") + call + " failed (error " + std::to_string(int(code)) +
                             ")");
}

// The other way, for a callback PETSc calls: f's exception as an error code PETSc passes up (the
// call that failed has printed its trace), so that none crosses PETSc's C frames.
template <class F>
PetscErrorCode guarded(F&& f) {
  try {
    f();
  } catch (const std::exception&) {
    return PETSC_ERR_LIB;
  }
  return 0;
}

}  // namespace mpstopo::distributed

#define MPSTOPO_PETSC(call) ::mpstopo::distributed::petsc_check((call), #call)
