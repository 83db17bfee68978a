// Axis-aligned boxes: the domain is a union of them, supports, loads and probes select
// particles with them.
#pragma once

namespace mpstopo {

struct Box {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;

  // Bounds inclusive, with a tolerance (in m) for coordinates that were written in decimal.
  bool contains(double x, double y, double tolerance) const {
    return x >= xmin - tolerance && x <= xmax + tolerance && y >= ymin - tolerance && y <= ymax + tolerance;
  }
};

}  // namespace mpstopo
