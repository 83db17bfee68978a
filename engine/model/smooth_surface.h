// A smooth closed surface of a set of cells of the cubic lattice, for a printer or a CAD program:
// the cells' occupancy (1 in a cell, 0 outside) at the cells' centres, blurred by a Gaussian of
// standard deviation `sigma` cells, and its level set f = c by marching tetrahedra (each cube of
// eight neighbouring centres cut into the six tetrahedra around its main diagonal, the same in
// every cube, so that neighbouring cubes cut their shared faces alike). A point where the surface
// crosses an edge of the grid is found from that edge's two values alone, so the tetrahedra that
// share the edge share the point to the bit: the surface is closed, every edge of two triangles,
// and the triangles turn counter-clockwise seen from outside. The level c is chosen (by bisection)
// so that the enclosed volume is the cells' to within `volume_tolerance`: blurring rounds convex
// edges off and fills concave ones, and the level keeps the part's mass.
//
// A crossing is kept at least 1e-3 of a cell from the grid's points, so that no triangle collapses
// to a segment or a point in the float coordinates of an STL file.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/model/cell_surface.h"

namespace mpstopo {

struct SmoothSurface {
  std::vector<SurfaceTriangle> triangles;
  double level = 0.5;  // c
  double volume = 0;   // enclosed, m^3
};

// Cells as for cell_surface (engine/model/cell_surface.h), each at most once.
SmoothSurface smooth_surface(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                             const std::vector<std::int32_t>& k, double spacing, double sigma = 0.8,
                             double volume_tolerance = 1e-3);

}  // namespace mpstopo
