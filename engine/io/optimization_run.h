// `mpstopo optimize`: optimise a scene's design and write its history, design and pictures.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>

#include "engine/io/scene.h"

namespace mpstopo {

struct OptimizationOptions {
  int picture_every = 10;  // also write the picture and .vtu of every Nth stage (0: final only)
};

struct OptimizationOutcome {
  bool valid = false;  // every stage converged and the design is at the target mass
  nlohmann::json summary;
};

// Writes history.csv, summary.json, final_particles.csv, topology.png, relative_std.png (the
// history of the relative standard deviation and the mass ratio), stage pictures
// topology_stage_NNNN.png, stage_NNNN.vtu and stages.pvd into out_dir. A line per stage goes
// to `log` unless it is null.
OptimizationOutcome run_optimization(const Scene& scene, const std::filesystem::path& out_dir,
                                     const OptimizationOptions& options, std::ostream* log);

}  // namespace mpstopo
