// The design as geometry for drawing and CAD programs: its outline as SVG and DXF, and the
// solid extruded by the thickness as STL.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/model/cell_outline.h"
#include "engine/model/cell_surface.h"
#include "engine/model/smooth_surface.h"

namespace mpstopo {

// The cells of a design and the lattice they sit on.
struct DesignCells {
  std::vector<std::int32_t> i, j;  // cell (i, j) spans [i l0, (i + 1) l0] x [j l0, (j + 1) l0]
  std::vector<std::int32_t> k;     // on the cubic lattice, and [k l0, (k + 1) l0] in z; else empty
  double spacing = 0;              // l0, m
  double thickness = 0;            // m, out of plane (the square lattice's)
};

// SVG, one path of every loop (fill rule even-odd: holes show as holes), in millimetres
// (1 user unit = 1 mm), y up as in the scene.
void write_outline_svg(const std::filesystem::path& file, const CellOutline& outline, double spacing,
                       const std::string& title);

// DXF (AutoCAD R12 text, which every CAD program reads): one closed POLYLINE a loop, on layer
// OUTLINE or HOLES, coordinates in metres ($INSUNITS 6).
void write_outline_dxf(const std::filesystem::path& file, const CellOutline& outline, double spacing);

// Binary STL of the cells extruded from z = 0 to the thickness, in metres: two triangles for
// each cell's top and bottom and for each boundary edge's wall, outward normals. Every edge is
// shared by two triangles, except where cells meet only at a corner: the vertical edge there
// belongs to both cells' walls, four triangles, as the cells do. `outline`: the cells'
// unsmoothed outline (cell_outline(..., false)), whose edges the walls follow.
void write_design_stl(const std::filesystem::path& file, const DesignCells& cells,
                      const CellOutline& outline);

// Binary STL of the closed surface of cells of the cubic lattice (engine/model/cell_surface.h):
// every edge of two triangles, outward normals, in metres. Returns the surface written.
CellSurface write_cells_stl(const std::filesystem::path& file, const DesignCells& cells);
// The smooth closed surface of the same cells (engine/model/smooth_surface.h: the blurred
// occupancy's level set that encloses the cells' volume) for a printer or a CAD program.
SmoothSurface write_smooth_stl(const std::filesystem::path& file, const DesignCells& cells);

enum class GeometryFormat { svg, dxf, stl };
// "svg", "dxf", "stl"; throws std::invalid_argument naming the text otherwise.
GeometryFormat geometry_format(const std::string& text);

// design.svg, design.dxf and design.stl in `dir`, those of `formats`, the outline smoothed or
// not (the STL follows the cells); each outline is found once for all of them. Returns the files.
std::vector<std::filesystem::path> write_design_files(const std::filesystem::path& dir,
                                                      const DesignCells& cells,
                                                      const std::vector<GeometryFormat>& formats, bool smooth,
                                                      const std::string& title);

}  // namespace mpstopo
