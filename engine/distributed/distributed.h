// mpstopo across MPI ranks, on PETSc: the face of the distributed path (CMake target
// mpstopo::distributed). No PETSc or MPI type appears here, so a program includes it without
// either's headers.
//
//   mpstopo::distributed::Session session(petsc_options);   // MPI and PETSc, once a process
//   auto backend = mpstopo::distributed::petsc_backend();
//   mpstopo::simulate(scene, out_dir, &std::cerr, nullptr, backend.get());
//
// Every rank reads the same scene; rank 0 builds the whole reference body's cells and conditions
// (no bonds) and checks them, the backend cuts the lattice into boxes (a DMDA), every other rank
// builds only its box and halo, every rank the bonds of its own body; the backend solves and
// gathers the result to rank 0; each rank writes its piece of state.pvtu, rank 0 the other files
// (engine/io/static_backend.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/io/static_backend.h"

namespace mpstopo::distributed {

// MPI and PETSc initialised for the life of the object (one a process), with `options` (the
// words of a command line: "-ksp_monitor", "-pc_type", "mg", ...) in PETSc's options database,
// after those of the PETSC_OPTIONS environment variable.
class Session {
 public:
  explicit Session(const std::vector<std::string>& options = {});
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// The PETSc backend of `mpstopo simulate` over every rank of the session's MPI_COMM_WORLD.
std::unique_ptr<StaticBackend> petsc_backend();

// Ends every rank of the run with `code` (MPI_Abort): a rank that fails alone cannot leave the
// others waiting in a collective.
[[noreturn]] void abort_all(int code);

}  // namespace mpstopo::distributed
