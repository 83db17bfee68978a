// Whether the supports of a body stop every rigid motion of every connected piece of it: the
// condition for a static solve to have a unique answer (and for its stiffness to be regular).
//
// The rigid motions of a piece are the translations (1, 0, 0), (0, 1, 0) and the rotation
// (-(y - yc), x - xc, 1) in (ux, uy, theta). The fixed dofs stop them all when the 3 x 3 Gram
// matrix of these motions restricted to the fixed dofs is regular.
#pragma once

#include <string>

#include "engine/model/body.h"

namespace mpstopo {

// Empty if every piece is held; otherwise a sentence naming the first free piece.
template <class Real>
std::string unsupported_piece(const Body<Real, 2>& body);

}  // namespace mpstopo
