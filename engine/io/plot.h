// Line plots (PNG, SVG or PDF by the file's extension): one or more series of (x, y), linear or
// logarithmic axes, a legend.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/colour.h"

namespace mpstopo {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  Rgb colour{31, 119, 180};
  bool markers = true;
  bool lines = true;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  int width = 960, height = 600;
};

// Throws EnvironmentError naming the file when it cannot write.
void write_plot(const std::filesystem::path& file, const std::vector<PlotSeries>& series,
                const PlotOptions& options);

// Distinct colours for series k = 0, 1, ...
Rgb series_colour(std::size_t k);

}  // namespace mpstopo
