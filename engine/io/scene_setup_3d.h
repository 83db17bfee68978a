// From a 3D scene ([lattice] dimension = 3, Scene::solid) to what the engine takes: a body on the
// cubic lattice with its supports and loads, and the particles each probe averages.
#pragma once

#include <string>
#include <vector>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/model/body.h"
#include "engine/model/lattice_body.h"
#include "engine/model/probe.h"

namespace mpstopo {

// Throws InputError when the domain holds no cell centre, when it would not fit this machine, or
// when a void box, support, load or probe selects no particle, naming it.
template <class Real>
Body<Real, 3> build_body_3d(const Scene& scene);

// The body of a scene of either lattice (engine/model/lattice_body.h): build_body for Dimension 2,
// build_body_3d for 3.
template <class Real, int Dimension>
Body<Real, Dimension> build_lattice_body(const Scene& scene) {
  if constexpr (Dimension == 3)
    return build_body_3d<Real>(scene);
  else
    return build_body<Real>(scene);
}

// The scene's load cases ([[load]] case) on the cubic lattice, each load as the force on a cell
// (engine/io/scene_setup.h says the same of the square lattice); empty when the loads name none.
template <class Real>
std::vector<LoadCase> load_cases(const Scene& scene, const Body<Real, 3>& full);

template <class Real>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real, 3>& body);

// The scene's warnings (Scene::warnings) and those its body shows, as on the square lattice
// (engine/io/scene_setup.h).
template <class Real>
std::vector<std::string> scene_warnings(const Scene& scene, const Body<Real, 3>& body);

}  // namespace mpstopo
