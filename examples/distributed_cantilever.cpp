// A scene solved across MPI ranks through the installed package's distributed face: what
// `mpirun -np N mpstopo simulate SCENE -o DIR` does, in a program of one's own. Every rank reads
// the scene; rank 0 prints and writes the files, every rank its piece of state.pvtu.
//
//   mpirun -np 2 distributed_cantilever scenes/cantilever.toml out [PETSc options...]
//
// Prints, on rank 0, the probes' displacements, as summary.json has them.
#include <mpstopo/mpstopo_distributed.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCENE OUT_DIR [PETSc options...]\n", argv[0]);
    return 2;
  }
  const mpstopo::distributed::Session session(std::vector<std::string>(argv + 3, argv + argc));
  try {
    const mpstopo::Scene scene = mpstopo::load_scene(argv[1]);
    const auto backend = mpstopo::distributed::petsc_backend();
    const mpstopo::SimulationOutcome outcome =
        mpstopo::simulate(scene, argv[2], session.rank() == 0 ? &std::cerr : nullptr, nullptr, backend.get());
    if (session.rank() == 0)
      for (const auto& [name, probe] : outcome.summary["probes"].items())
        std::printf("%s: %s on %d ranks\n", name.c_str(), probe["displacement"].dump().c_str(),
                    session.size());
    return outcome.valid ? 0 : 1;
  } catch (const std::exception& e) {
    // The same scene on every rank: every rank refuses it alike, and rank 0 says why.
    if (session.rank() == 0) std::fprintf(stderr, "distributed_cantilever: %s\n", e.what());
    return 2;
  }
}
