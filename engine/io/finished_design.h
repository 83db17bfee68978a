// The design of a finished (or interrupted) optimisation, read back from its folder, for
// `mpstopo export`.
#pragma once

#include <filesystem>
#include <string>

#include "engine/io/design_files.h"

namespace mpstopo {

struct FinishedDesign {
  DesignCells cells;
  std::string name;  // the scene's
};

// From DIR/summary.json (spacing, thickness, name) and DIR/final_particles.csv (the cells).
// Throws InputError naming the file and what is wrong with it.
FinishedDesign read_finished_design(const std::filesystem::path& dir);

}  // namespace mpstopo
