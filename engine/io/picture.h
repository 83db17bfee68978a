// Pictures of a body (engine/io/figure.h: PNG, SVG or PDF by the file's extension): one square
// per particle coloured by a value, on axes in the scene's length unit, with a colour bar, the
// design domain's removed material, supports and loads marked, and a title.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace mpstopo {

struct ParticleSquare {
  double x, y;  // centre, m (reference or deformed position)
  double value;
  double rotation = 0;  // of the square, rad (the particle's rotation in a deformed picture)
};

struct LoadArrow {
  double x, y;    // where the load acts, m
  double fx, fy;  // its direction (any length)
};

struct PictureOptions {
  std::string title;
  std::string quantity = "von Mises stress";  // the colour bar's label
  std::string unit;                           // of the values ("" for none)
  std::string length_unit = "m";              // of the axes ("" for none)
  std::string x_axis = "x", y_axis = "y";     // the page's horizontal and vertical axes' names
  double spacing = 0;                         // side of a square, m
  int max_width = 1200;                       // of the drawing area, pixels, at most
  int max_height = 800;
  bool fixed_range = false;  // use [range_min, range_max] instead of the values' own range
  double range_min = 0, range_max = 1;
  // Centres of every cell of the design domain: light grey where no square covers it (removed
  // material); outside the domain (holes, void) stays white.
  std::vector<std::array<double, 2>> domain;
  std::vector<std::array<double, 2>> supports;  // centres of supported particles: dark, hatched
  std::vector<LoadArrow> loads;                 // red arrows
};

// Writes the picture; throws EnvironmentError naming the file when it cannot.
void write_picture(const std::filesystem::path& file, const std::vector<ParticleSquare>& squares,
                   const PictureOptions& options);

}  // namespace mpstopo
