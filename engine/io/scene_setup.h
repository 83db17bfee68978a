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

// Throws InputError when a support, load or probe selects no particle, naming it.
template <class Real>
Body<Real, 2> build_body(const Scene& scene);

// Fixed dofs from the supports and dead loads from the loads; clears the previous ones.
// The frozen flags of an optimisation are kept.
template <class Real>
void apply_conditions(const Scene& scene, Body<Real, 2>& body);

// The scene's load cases ([[load]] case) on the full body, in the order their names first
// appear; empty when the loads name no case. A body built from the scene carries every case's
// loads at once (what `mpstopo simulate` solves).
template <class Real>
std::vector<LoadCase> load_cases(const Scene& scene, const Body<Real, 2>& full);

template <class Real>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real, 2>& body);

// The scene's warnings (Scene::warnings) and those its body shows: a load whose every particle
// is fixed in the load's directions (the supports take it, nothing deforms), damping on a body
// without supports (a free body has no lowest frequency to damp).
template <class Real>
std::vector<std::string> scene_warnings(const Scene& scene, const Body<Real, 2>& body);

// What scene_warnings finds, on either lattice: whether every particle a load's box selects is
// fixed in each direction the load pushes; the warnings' sentences, the load's by its number
// (from 1) and its box as the scene wrote it.
template <class Real, int Dimension>
bool held_by_supports(const Body<Real, Dimension>& body, const Box<Dimension>& box,
                      const Vector<Dimension>& load);
std::string held_load_warning(const Scene& scene, std::size_t number, const std::string& box);
std::string undamped_free_body_warning(const Scene& scene);

}  // namespace mpstopo
