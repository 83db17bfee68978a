// Who solves the statics of `mpstopo simulate`: the engine itself in this process (the default,
// engine/solve/static_solver.h), or another engine behind this interface: the PETSc path across
// MPI ranks (engine/distributed/), which the io layer does not include. Every rank runs the same
// simulation of the same scene. The rank that writes the files builds the whole reference body,
// its cells and conditions only (build_body(scene, BodyBonds::none): a backend builds the bonds of
// each rank's part alone), and checks it; once every rank has accepted the scene, it tells the
// others the cells' bounds and the loads' counts (broadcast), the backend cuts the cells into the
// ranks' parts (partition), and every other rank builds only its part with a halo
// (build_body_part). The solve leaves, where the files are written, the equilibrium's state,
// forces and stresses (von Mises included) of every particle in the whole body; on another rank
// its body becomes that rank's own particles and their neighbours, with the equilibrium. Each
// rank writes its piece of the .vtu, one rank the rest.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

class StaticBackend {
 public:
  virtual ~StaticBackend() = default;
  virtual std::string name() const = 0;  // summary.json "backend"
  virtual int ranks() const = 0;         // summary.json "ranks"
  virtual int rank() const = 0;          // this process's, 0 to ranks() - 1
  // This process writes the run's files and progress lines (rank 0 of a distributed run).
  virtual bool writes_files() const = 0;
  // A solve of solve_static's contract, collective over the ranks; the state it leaves is the
  // equilibrium, on every rank.
  virtual StaticResult solve(Body<float, 2>& body, const StaticSettings& settings) = 0;
  virtual StaticResult solve(Body<double, 2>& body, const StaticSettings& settings) = 0;
  virtual StaticResult solve(Body<float, 3>& body, const StaticSettings& settings) = 0;
  virtual StaticResult solve(Body<double, 3>& body, const StaticSettings& settings) = 0;
  // The body's particles this rank owns in the last solve (indices into its columns as the solve
  // left them, ascending): its piece of the parallel .vtu.
  virtual const std::vector<std::size_t>& owned_cells() const = 0;
  // The stability limit of the last solve's body, 2 / (1.02 omega_max) as stable_time_step
  // (engine/solve/frequencies.h) gives it, estimated in solve(); none if it was refused.
  virtual std::optional<double> stability_limit() const = 0;
  // Collective: the lowest rank that refused the scene (its checks threw InputError there), or -1
  // if every rank accepted it. A run calls it once: a simulation after the scene and its body are
  // checked, before any other collective; a rank that refused the scene instead (with false), so
  // that the others learn of it and stop rather than wait for that rank in a collective.
  virtual int first_refusing_rank(bool accepted) = 0;
  // Whether this rank has called first_refusing_rank in this run, and what it answered.
  virtual bool acceptance_known() const = 0;
  virtual int refusing_rank() const = 0;
  // Collective: `values` as the rank that writes the files has them, on every rank.
  virtual void broadcast(std::vector<double>& values) = 0;
  // Collective: cuts the cells from lo to hi (inclusive) of a body of the lattice of `dimension`,
  // whose stencil reaches `reach` cells, into the ranks' parts for the solves that follow, and
  // answers in part_lo, part_hi the cells this rank's body must hold: its part and a halo.
  virtual void partition(int dimension, int reach, const LatticeCell& lo, const LatticeCell& hi,
                         LatticeCell& part_lo, LatticeCell& part_hi) = 0;
  // Returns once every rank has called it (collective): the pieces of a parallel file are written.
  virtual void barrier() = 0;
};

}  // namespace mpstopo
