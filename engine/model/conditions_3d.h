// Supports, dead loads and probes on the particles of a 3D box (engine/model/conditions.h and
// engine/model/probe.h on the cubic lattice). A box selects the particles whose reference centre
// lies inside it (bounds inclusive, to 1e-9 l0); each function returns how many it selected.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "engine/model/body_3d.h"

namespace mpstopo {

// Which of the six unknowns a support holds at zero: bit d for unknown d (0-2 displacement x, y,
// z; 3-5 rotation about x, y, z). fix_all holds the particle; fix_displacement lets it turn.
enum : unsigned { fix_all = 0x3f, fix_displacement = 0x07 };

template <class Real>
std::vector<std::size_t> particles_in(const Body3<Real>& body, const Box3& box);

template <class Real>
std::size_t fix(Body3<Real>& body, const Box3& box, unsigned unknowns = fix_all);

// A dead force (N in total, shared equally by the particles in the box) added to their loads.
template <class Real>
std::size_t apply_force(Body3<Real>& body, const Box3& box, const std::array<double, 3>& force);

// Mean displacement of the selected particles.
template <class Real>
std::array<double, 3> mean_displacement(const Body3<Real>& body, const std::vector<std::size_t>& particles);

}  // namespace mpstopo
