// From a scene to what the engine takes: a body ready to solve (particles in the domain, bonds,
// supports, loads), the particles each probe averages, and the solvers' settings.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/io/scene.h"
#include "engine/model/body.h"
#include "engine/model/probe.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

// The scene's body on its lattice (Dimension 2 for [lattice] dimension = 2, 3 for 3): particles in
// the domain, bonds, supports and loads. Throws InputError when the domain holds no cell centre,
// when it would not fit this machine, or when a void shape, support, load or probe selects no
// particle, naming it. With BodyBonds::none the bond table is left empty (and so is the lattice
// index): for a distributed solve, whose ranks build the bonds of their own boxes
// (engine/io/static_backend.h), so that no rank holds the whole body's (256 bytes a particle in 3D).
enum class BodyBonds { built, none };
template <class Real, int Dimension = 2>
Body<Real, Dimension> build_body(const Scene& scene, BodyBonds bonds = BodyBonds::built);

// One rank's part of the scene's body for a distributed solve: the cells from lo to hi
// (inclusive, k = 0 on the square lattice), their supports and loads, no bonds. None of
// build_body's checks, which are questions about the whole body (the rank that builds the whole
// one makes them). A load is shared among the whole body's particles in its box,
// whole_load_counts[l] of them for load l (load_counts of the whole body), so that every particle
// carries the same load as in the whole body, to the bit.
template <class Real, int Dimension>
Body<Real, Dimension> build_body_part(const Scene& scene, const LatticeCell& lo, const LatticeCell& hi,
                                      const std::vector<std::size_t>& whole_load_counts);
// The particles of the body in each load's box, in the order of the scene's loads.
template <class Real, int Dimension>
std::vector<std::size_t> load_counts(const Scene& scene, const Body<Real, Dimension>& body);

// Fixed dofs from the supports and dead loads from the loads; clears the previous ones.
// The frozen flags of an optimisation are kept.
template <class Real, int Dimension>
void apply_conditions(const Scene& scene, Body<Real, Dimension>& body);

// The scene's load cases ([[load]] case) on the full body, in the order their names first
// appear, each load as the force on a cell; empty when the loads name no case. A body built from
// the scene carries every case's loads at once (what `mpstopo simulate` solves).
template <class Real, int Dimension>
std::vector<LoadCase> load_cases(const Scene& scene, const Body<Real, Dimension>& full);

template <class Real, int Dimension>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real, Dimension>& body);

// The scene's warnings (Scene::warnings) and those its body shows: a load whose every particle
// is fixed in the load's directions (the supports take it, nothing deforms), damping on a body
// without supports (a free body has no lowest frequency to damp).
template <class Real, int Dimension>
std::vector<std::string> scene_warnings(const Scene& scene, const Body<Real, Dimension>& body);

// Whether every particle a box selects is fixed in each direction a load pushes (scene_warnings).
template <class Real, int Dimension>
bool held_by_supports(const Body<Real, Dimension>& body, const Box<Dimension>& box,
                      const Vector<Dimension>& load);

}  // namespace mpstopo
