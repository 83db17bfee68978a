// A probe: a named set of particles whose mean displacement a run reports (a load point, a tip).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/box.h"

namespace mpstopo {

struct ProbeSelection {
  std::string name;
  std::vector<std::size_t> particles;
};

// The particles whose reference centre lies in the box (bounds inclusive, to 1e-9 l0).
template <class Real>
std::vector<std::size_t> particles_in(const Body<Real>& body, const Box& box);

// Mean displacement of the selected particles.
template <class Real>
std::array<double, 2> probe_displacement(const Body<Real>& body, const ProbeSelection& probe);

}  // namespace mpstopo
