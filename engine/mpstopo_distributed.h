// mpstopo's static solve across MPI ranks, on PETSc (built when PETSc and MPI are found).
//
//   #include <mpstopo/mpstopo_distributed.h>   // link mpstopo::distributed (which brings mpstopo::io)
//
// A program run under mpirun: every rank reads the same scene, and simulate() solves it on the
// ranks' boxes of the lattice; rank 0 writes the files, each rank its piece of state.pvtu
// (README, "Across MPI ranks"; examples/distributed_cantilever.cpp).
//
//      mpstopo::distributed::Session session({"-ksp_monitor"});   // MPI and PETSc, once a process
//      const mpstopo::Scene scene = mpstopo::load_scene("scenes/cantilever.toml");
//      const auto backend = mpstopo::distributed::petsc_backend();
//      mpstopo::simulate(scene, "out", session.rank() == 0 ? &std::cerr : nullptr, nullptr,
//                        backend.get());
//
// No PETSc or MPI header is included here: a program needs neither's to use it.
#pragma once

#include <mpstopo/mpstopo_io.h>

#include "engine/distributed/distributed.h"
#include "engine/io/static_backend.h"
