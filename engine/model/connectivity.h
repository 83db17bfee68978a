// Which particles carry load in principle.
//
// A particle in no triangle of bonds is a mechanism: hanging on one bond it can swing while its
// rotation cancels the shear, and a chain one particle wide has an alternating-rotation mode.
// More generally a triangle of bonds is rigid and so is a cluster of triangles that share
// bonds, but two clusters that meet at one particle, or through one bond in no triangle, form a
// hinge. None of these carries load, and each makes the static stiffness singular. The parts
// that stay are those reached from the supports through triangles that share bonds.
#pragma once

#include <string>
#include <vector>

#include "engine/model/body.h"

namespace mpstopo {

// B: a Body of either lattice (engine/model/lattice_body.h) in what follows, unless it says
// Body<Real, 2>.

// reached[p]: p is joined to a supported particle through bonds.
template <class B>
std::vector<bool> connected_to_supports(const B& body);

// reached[p]: p is joined to a supported particle through a chain of cells that share a face:
// the material is one piece, as a drawing of the cells shows it (bonds reach further, across a
// gap of one cell, which connected_to_supports counts as joined).
template <class B>
std::vector<bool> joined_through_faces(const B& body);

// Whether a design is one piece with its supports, and what is not.
struct DesignConnectivity {
  bool connected = true;
  std::size_t apart = 0;         // particles not joined through faces to a support
  std::size_t frozen_apart = 0;  // of which frozen (an island of non-design material)
  std::size_t loaded_apart = 0;  // of which loaded
  std::string why;               // empty if connected
};
template <class B>
DesignConnectivity design_connectivity(const B& body);

// in[p]: p and two of its bonded neighbours are bonded to each other.
template <class B>
std::vector<bool> in_a_triangle(const B& body);

// attached[p]: p is supported, or a vertex of a triangle reached from a triangle with a
// supported vertex through a chain of triangles each sharing a bond with the next.
template <class Real>
std::vector<bool> rigidly_attached(const Body<Real, 2>& body);

// On the cubic lattice, where triangles sharing bonds still fold about the bonds they share:
// attached[p]: p is supported; or a particle of a block of 2 x 2 x 2 particles (a rigid cluster)
// joined through squares of four shared particles to a block that holds a supported particle; or
// reached from those by adding one particle at a time that is bonded to attached particles in three
// directions that span space (the 3D counterpart of a triangle: with three of them it makes a
// tetrahedron on a rigid base, so its place and, through its bonds' shear, its rotation are fixed).
// A plate one cell thick beyond its first row, a chain, and a part that meets the rest along a
// line or at a point are not attached.
template <class Real>
std::vector<bool> rigidly_attached(const Body<Real, 3>& body);

}  // namespace mpstopo
