// Axis-aligned boxes of a lattice's space: a domain is a union of them, and supports, loads and
// probes select particles with them. Box<2> is [xmin, ymin, xmax, ymax], Box<3> the same with z
// added in place, [xmin, ymin, zmin, xmax, ymax, zmax], which is how a scene writes them.
#pragma once

#include <array>
#include <type_traits>

namespace mpstopo {

// A force, displacement or point of a lattice's space. Taken by the functions over a
// Body<Real, Dimension> as a non-deduced argument, so that the body alone decides the dimension
// (std::array's size is not an int) and a braced list serves as well as an array.
template <int Dimension>
using Vector = std::type_identity_t<std::array<double, Dimension>>;

template <int Dimension>
struct Box;

template <>
struct Box<2> {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;

  // Bounds inclusive, with a tolerance (in m) for coordinates that were written in decimal.
  bool contains(double x, double y, double tolerance) const {
    return x >= xmin - tolerance && x <= xmax + tolerance && y >= ymin - tolerance && y <= ymax + tolerance;
  }
  bool contains(const std::array<double, 2>& x, double tolerance) const {
    return contains(x[0], x[1], tolerance);
  }
};

template <>
struct Box<3> {
  double xmin = 0, ymin = 0, zmin = 0, xmax = 0, ymax = 0, zmax = 0;

  bool contains(double x, double y, double z, double tolerance) const {
    return x >= xmin - tolerance && x <= xmax + tolerance && y >= ymin - tolerance && y <= ymax + tolerance &&
           z >= zmin - tolerance && z <= zmax + tolerance;
  }
  bool contains(const std::array<double, 3>& x, double tolerance) const {
    return contains(x[0], x[1], x[2], tolerance);
  }
};

}  // namespace mpstopo
