// Designs side by side on one figure (PNG, SVG or PDF by the file's extension): each a panel of
// its cells in dark grey over its domain's cells in light grey, drawn at one scale with a title
// above it, so that designs of one scene at different lattice spacings can be compared by eye.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/design_files.h"

namespace mpstopo {

struct DesignPanel {
  std::string title;
  DesignCells design;  // the material
  DesignCells domain;  // the cells it was designed in (the same spacing), drawn light grey
};

// `columns` panels a row; each panel is `panel_width` pixels (points) wide. Throws
// EnvironmentError naming the file when it cannot write it.
void write_design_panels(const std::filesystem::path& file, const std::vector<DesignPanel>& panels,
                         const std::string& title, int columns = 2, double panel_width = 480);

}  // namespace mpstopo
