// A design domain drawn as a picture: one pixel a lattice cell, its colour saying what the cell is.
#pragma once

#include <filesystem>

#include "engine/model/region.h"

namespace mpstopo {

struct DomainImage {
  Region solid;   // cells of material (black or red pixels)
  Region frozen;  // of which never removed (red)
  int width = 0, height = 0;
};

// Reads a PNG. The pixel in column c from the left and row r from the top is the cell
// (i0 + c, j0 + height - 1 - r): the picture's lower-left corner sits at the lattice corner
// (i0 l0, j0 l0). Colours: a red pixel (red above 1/2, green and blue below) is frozen material;
// another pixel darker than mid-grey (or opaque: alpha counts as white below 1/2) is material;
// the rest is void. Throws InputError naming the file when it is not a PNG it can read.
DomainImage read_domain_image(const std::filesystem::path& file, std::int32_t i0, std::int32_t j0);

}  // namespace mpstopo
