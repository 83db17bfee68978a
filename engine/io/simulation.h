// `mpstopo simulate`: run one scene (static or dynamic) and write its results.
#pragma once

#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>

#include "engine/io/scene.h"

namespace mpstopo {

class StaticBackend;  // engine/io/static_backend.h (installed with <mpstopo/mpstopo_distributed.h>)

struct SimulationOutcome {
  bool valid = false;        // static: converged; dynamic: reached end_time with a finite state
  bool interrupted = false;  // the interrupt flag ended the solve
  nlohmann::json summary;
};

// Writes summary.json ("status": "running" until the run ends), particles.csv, state.vtu,
// von_mises.png and (dynamic) probes.csv into out_dir, created once the scene is checked (a
// previous run's files there are removed first); every file whole (engine/io/output_file.h).
// Progress lines go to `log` unless it is null. `interrupt`, when set (a signal handler's, say),
// ends the solve: the state reached is written, "status": "interrupted".
// A backend, when given, solves the statics (engine/io/static_backend.h): the folder, the files
// and the progress lines are then the work of the process whose backend writes_files() alone,
// except that on more than one rank the state is state.pvtu with one piece a rank
// (state_NNNN.vtu, each written by its rank); summary.json records the backend's name and ranks
// ("backend": "engine", "ranks": 1 without one). A
// dynamic analysis is the engine's own: with a backend it is refused (InputError).
SimulationOutcome simulate(const Scene& scene, const std::filesystem::path& out_dir, std::ostream* log,
                           const std::atomic<bool>* interrupt = nullptr, StaticBackend* backend = nullptr);

}  // namespace mpstopo
