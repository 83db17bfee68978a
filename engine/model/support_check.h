// Whether the supports of a body stop every rigid motion of every connected piece of it: the
// condition for a static solve to have a unique answer (and for its stiffness to be regular).
//
// The rigid motions of a piece on the square lattice are the translations (1, 0, 0), (0, 1, 0)
// and the rotation (-(y - yc), x - xc, 1) in (ux, uy, theta); on the cubic lattice the three
// translations and the three rotations about the axes through the centroid, u = e x (x - xc) and
// the rotation vector e. The fixed dofs stop them all when the Gram matrix of these motions
// restricted to the fixed dofs (3 x 3, or 6 x 6) is regular.
#pragma once

#include <string>

#include "engine/model/body.h"

namespace mpstopo {

// Empty if every piece is held; otherwise a sentence naming the first free piece.
template <class Real, int Dimension>
std::string unsupported_piece(const Body<Real, Dimension>& body);

}  // namespace mpstopo
