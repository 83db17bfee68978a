// From a scene to a body ready to solve: particles in the domain, bonds, supports, loads and
// the particles each probe averages.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/body.h"
#include "engine/scene.h"

namespace mpstopo {

struct ProbeSelection {
  std::string name;
  std::vector<std::size_t> particles;
};

// Throws InputError when a support, load or probe selects no particle, naming it.
template <class Real>
Body<Real> build_body(const Scene& scene);

// Fixed dofs from the supports and dead loads from the loads; clears the previous ones.
// `extra_flags` (e.g. frozen) are kept.
template <class Real>
void apply_conditions(const Scene& scene, Body<Real>& body);

template <class Real>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real>& body);

// Mean displacement of the selected particles.
template <class Real>
std::array<double, 2> probe_displacement(const Body<Real>& body, const ProbeSelection& probe);

}  // namespace mpstopo
