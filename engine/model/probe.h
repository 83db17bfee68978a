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
template <class Real, int Dimension>
std::vector<std::size_t> particles_in(const Body<Real, Dimension>& body, const Box<Dimension>& box);

// Mean displacement of the selected particles (zero for none).
template <class Real, int Dimension>
Vector<Dimension> mean_displacement(const Body<Real, Dimension>& body,
                                    const std::vector<std::size_t>& particles);

template <class Real, int Dimension>
Vector<Dimension> probe_displacement(const Body<Real, Dimension>& body, const ProbeSelection& probe) {
  return mean_displacement(body, probe.particles);
}

}  // namespace mpstopo
