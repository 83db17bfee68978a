// Supports and dead loads on the particles of a box: how a scene's [[support]] and [[load]]
// tables act, and how a program that builds a body from code holds and loads it.
//
// A box selects the particles whose reference centre lies inside it (bounds inclusive, to 1e-9
// l0: engine/model/probe.h). Each function returns how many particles it selected; a box that
// selects none changes nothing (the scene reader makes that an error).
#pragma once

#include <cstddef>

#include "engine/model/body.h"
#include "engine/model/box.h"

namespace mpstopo {

// Which dofs a support holds at zero.
struct Fixity {
  bool x = true, y = true, rotation = true;
};

// Holds the chosen dofs of the particles in the box at zero displacement (and rotation).
template <class Real>
std::size_t fix(Body<Real>& body, const Box& box, Fixity fixity = {});

// A dead force (N in total, shared equally by the particles in the box) added to their loads.
template <class Real>
std::size_t apply_force(Body<Real>& body, const Box& box, double fx, double fy);

// A dead traction (Pa on each selected particle's face of l0 x thickness) added to their loads.
template <class Real>
std::size_t apply_traction(Body<Real>& body, const Box& box, double tx, double ty);

// Removes every support and load (the frozen flags of an optimisation stay).
template <class Real>
void clear_conditions(Body<Real>& body);

}  // namespace mpstopo
