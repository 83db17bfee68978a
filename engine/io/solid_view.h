// A rendered view of cells of the cubic lattice (engine/io/figure.h: PNG, SVG or PDF by the file's
// extension): an oblique orthographic projection of the cells' faces that look towards the eye,
// drawn far to near (painter's order), each shaded by its angle to a light and coloured by a
// value, with the supports dark, the loads as arrows, the domain's bounding box as a wire frame,
// the axes' directions and a colour bar.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mpstopo {

// The directions of the view: the eye looks along -eye, from the +z side, turned `azimuth` towards
// +x and raised `elevation` towards +y (the scenes' y is up). Orthographic: a point's place on the
// page is (right . x, up . x), its nearness eye . x.
struct ViewBasis {
  std::array<double, 3> eye, right, up;
  static ViewBasis oblique(double azimuth = 0.5236, double elevation = 0.4363);  // 30 and 25 degrees
  double depth(const std::array<double, 3>& x) const;                            // larger is nearer the eye
  std::array<double, 2> page(const std::array<double, 3>& x) const;
};

// One cell of the view: its eight corners where the view draws them (corner c at the cell's
// low or high side in x, y, z by bits 0, 1, 2 of c: the reference cube, or the cube moved and
// deformed), its value, and which of its six faces (bits 0-5: -x, +x, -y, +y, -z, +z) are on the
// surface of the cells, the others being hidden by a neighbour.
struct SolidCell {
  std::array<std::array<double, 3>, 8> corners{};
  double value = 0;
  std::uint8_t surface_faces = 0x3f;
  bool support = false;  // drawn dark, not by its value
};

// The corners of a cube of side `spacing` centred at `centre` and turned by the rotation vector
// `rotation` about its centre.
std::array<std::array<double, 3>, 8> cube_corners(const std::array<double, 3>& centre, double spacing,
                                                  const std::array<double, 3>& rotation = {});

struct SolidArrow {
  std::array<double, 3> at, direction;  // where a load acts and its direction (any length)
};

struct SolidViewOptions {
  std::string title;
  std::string quantity = "von Mises stress";  // the colour bar's label
  std::string unit;                           // of the values ("" for none)
  double spacing = 0;                         // side of a cell, m
  int max_width = 1100;                       // of the drawing area, pixels, at most
  int max_height = 760;
  ViewBasis view = ViewBasis::oblique();
  // The domain's bounding box, drawn as a light wire frame behind the cells (none if lo >= hi).
  std::array<double, 3> box_lo{}, box_hi{};
  std::vector<SolidArrow> loads;
};

// A face of the view as drawn: its corners on the page (in metres of the projection), its shade
// (the fraction of the full colour the light gives it) and the cell it belongs to.
struct ViewFace {
  std::array<std::array<double, 2>, 4> corners;
  double depth = 0, shade = 1;
  std::size_t cell = 0;
};

// The surface faces that look towards the eye, far to near: what write_solid_view fills.
std::vector<ViewFace> visible_faces(const std::vector<SolidCell>& cells, const ViewBasis& view);

// Writes the view; throws EnvironmentError naming the file when it cannot, std::invalid_argument
// for a spacing that is not positive.
void write_solid_view(const std::filesystem::path& file, const std::vector<SolidCell>& cells,
                      const SolidViewOptions& options);

}  // namespace mpstopo
