// Axis-aligned boxes of the cubic lattice: a 3D domain is a union of them, and supports, loads and
// probes select particles with them. [xmin, ymin, zmin, xmax, ymax, zmax], the 2D box with z added.
#pragma once

namespace mpstopo {

struct Box3 {
  double xmin = 0, ymin = 0, zmin = 0, xmax = 0, ymax = 0, zmax = 0;

  // Bounds inclusive, with a tolerance (in m) for coordinates that were written in decimal.
  bool contains(double x, double y, double z, double tolerance) const {
    return x >= xmin - tolerance && x <= xmax + tolerance && y >= ymin - tolerance && y <= ymax + tolerance &&
           z >= zmin - tolerance && z <= zmax + tolerance;
  }
};

}  // namespace mpstopo
