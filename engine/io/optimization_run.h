// `mpstopo optimize`: optimise a scene's design and write its history, design and pictures.
#pragma once

#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/progress.h"
#include "engine/io/scene.h"

namespace mpstopo {

struct OptimizationOptions {
  int picture_every = 10;  // also write the picture and .vtu of every Nth stage (0: final only)
  // Go on from the folder's checkpoint.bin (engine/io/checkpoint.h) instead of starting anew.
  bool resume = false;
  // Set (by a signal handler, say) to end the run: the current solve stops, the files of the
  // last solved design are written with stop_reason "interrupted". May be null.
  const std::atomic<bool>* interrupt = nullptr;
  Verbosity verbosity = Verbosity::normal;
  // The final figures (topology, deformed, relative_std) in each of these: "png", "svg", "pdf".
  std::vector<std::string> figure_formats{"png"};
  double magnification = 0;  // of the deformed picture; 0: automatic (engine/io/body_pictures.h)
  bool terminal = false;     // the log is a terminal: the stage line is rewritten in place
};

struct OptimizationOutcome {
  bool valid = false;        // every stage converged and the design is at the target mass
  bool interrupted = false;  // the interrupt flag ended the run
  nlohmann::json summary;
};

// Writes into out_dir (created once the scene is checked; a previous run's files there are
// removed unless resuming): summary.json ("status": "running" until the run ends), history.csv
// (rewritten as each stage ends), checkpoint.bin (each stage), stage pictures
// topology_stage_NNNN.png with stage_NNNN.vtu and stages.pvd, and at the end
// final_particles.csv, final.vtu, topology.png, relative_std.png (the history of the relative
// standard deviation and the mass ratio) and the design's geometry: design.svg, design.dxf
// (outline) and design.stl (solid), engine/io/design_files.h. A 3D scene's run writes the same
// with the cubic lattice's pictures (the rendered view for topology and the stages, deformed.png
// and section_x/y/z.png) and, for the geometry, design.stl (the cells' closed surface) and
// design_smooth.stl (a smooth one of the same volume). Every file is written whole
// (engine/io/output_file.h). Progress (engine/io/progress.h) goes to `log` unless it is null. Throws
// InputError for a bad scene or checkpoint, EnvironmentError when a file cannot be written.
OptimizationOutcome run_optimization(const Scene& scene, const std::filesystem::path& out_dir,
                                     const OptimizationOptions& options, std::ostream* log);

}  // namespace mpstopo
