// Supports and dead loads on the particles of a box: how a scene's [[support]] and [[load]]
// tables act, and how a program that builds a body from code holds and loads it, on either
// lattice.
//
// A box selects the particles whose reference centre lies inside it (bounds inclusive, to 1e-9
// l0: engine/model/probe.h). Each function returns how many particles it selected; a box that
// selects none changes nothing (the scene reader makes that an error).
#pragma once

#include <array>
#include <cstddef>

#include "engine/model/body.h"
#include "engine/model/box.h"

namespace mpstopo {

// Which unknowns a support holds at zero: a mask of ParticleFlags<Dimension>::fixed(d) bits, d
// the unknown (ux, uy, theta on the square lattice; ux, uy, uz, then the rotation about x, y, z
// on the cubic one). The default holds every unknown; displacement_only lets the particle turn.
template <int Dimension>
inline constexpr unsigned all_unknowns = ParticleFlags<Dimension>::support;
template <int Dimension>
inline constexpr unsigned displacement_only = (1u << Dimension) - 1;

// Holds the chosen unknowns of the particles in the box at zero displacement (and rotation).
template <class Real, int Dimension>
std::size_t fix(Body<Real, Dimension>& body, const Box<Dimension>& box,
                unsigned unknowns = all_unknowns<Dimension>);

// A dead force (N in total, shared equally by the particles in the box) added to their loads.
// shared_by: how many particles share it, if not those of this body in the box (a rank's part of
// a body shares it with the whole body's); 0 for those.
template <class Real, int Dimension>
std::size_t apply_force(Body<Real, Dimension>& body, const Box<Dimension>& box,
                        const Vector<Dimension>& force, std::size_t shared_by = 0);

// A dead traction (Pa on each selected particle's face of l0 x thickness) added to their loads.
template <class Real>
std::size_t apply_traction(Body<Real, 2>& body, const Box<2>& box, const std::array<double, 2>& traction);

// Removes every support and load (the frozen flags of an optimisation stay).
template <class Real, int Dimension>
void clear_conditions(Body<Real, Dimension>& body);

}  // namespace mpstopo
