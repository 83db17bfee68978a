// `mpstopo simulate`: run one scene (static or dynamic) and write its results.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>

#include "engine/io/scene.h"

namespace mpstopo {

struct SimulationOutcome {
  bool valid = false;  // static: converged; dynamic: reached end_time with a finite state
  nlohmann::json summary;
};

// Writes summary.json, particles.csv, state.vtu, von_mises.png and (dynamic) probes.csv into
// out_dir.
// Progress lines go to `log` unless it is null.
SimulationOutcome simulate(const Scene& scene, const std::filesystem::path& out_dir, std::ostream* log);

}  // namespace mpstopo
