// Pictures of a body (PNG, via libpng): one square per particle, coloured by a per-particle
// value, with a colour scale and a title.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mpstopo {

struct ParticleSquare {
  double x, y;  // centre, m (reference or deformed position)
  double value;
};

struct PictureOptions {
  std::string title;
  std::string unit;      // printed after the scale values
  double spacing = 0;    // side of a square, m
  int max_width = 1200;  // pixels of the drawing area, at most
  int max_height = 800;
  bool fixed_range = false;  // use [range_min, range_max] instead of the values' own range
  double range_min = 0, range_max = 1;
};

// Writes the picture; throws std::runtime_error naming the file when it cannot.
void write_picture(const std::filesystem::path& file, const std::vector<ParticleSquare>& squares,
                   const PictureOptions& options);

}  // namespace mpstopo
