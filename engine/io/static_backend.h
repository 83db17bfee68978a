// Who solves the statics of `mpstopo simulate`: the engine itself in this process (the default,
// engine/solve/static_solver.h), or another engine behind this interface: the PETSc path across
// MPI ranks (engine/distributed/), which the io layer does not include. Every rank runs the same
// simulation on the same reference body; the backend partitions it, solves, and leaves the
// equilibrium in the body of the rank that writes the files.
#pragma once

#include <string>

#include "engine/model/body.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

class StaticBackend {
 public:
  virtual ~StaticBackend() = default;
  virtual std::string name() const = 0;  // summary.json "backend"
  virtual int ranks() const = 0;         // summary.json "ranks"
  // This process writes the run's files and progress lines (rank 0 of a distributed run).
  virtual bool writes_files() const = 0;
  // A solve of solve_static's contract, collective over the ranks; the state it leaves is the
  // equilibrium on the rank that writes files (and on the others what they own of it).
  virtual StaticResult solve(Body<float, 2>& body, const StaticSettings& settings) = 0;
  virtual StaticResult solve(Body<double, 2>& body, const StaticSettings& settings) = 0;
  virtual StaticResult solve(Body<float, 3>& body, const StaticSettings& settings) = 0;
  virtual StaticResult solve(Body<double, 3>& body, const StaticSettings& settings) = 0;
};

}  // namespace mpstopo
