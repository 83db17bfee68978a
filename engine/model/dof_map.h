// The equations of a body's free unknowns: equation number of each (particle, unknown), -1 for a
// fixed one. Unknowns by lattice (ParticleFlags<Dimension>::dofs of them): 0 x, 1 y, 2 theta on
// the square lattice; 0-2 the displacement, 3-5 the rotation vector on the cubic one.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/model/particles.h"

namespace mpstopo {

template <int Dimension>
struct DofMap {
  static constexpr int dofs = ParticleFlags<Dimension>::dofs;  // unknowns a particle
  std::vector<int> equation;                                   // [dofs p + dof]
  int count = 0;

  template <class Real>
  static DofMap of(const Particles<Real, Dimension>& particles) {
    DofMap map;
    map.equation.assign(std::size_t(dofs) * particles.size(), -1);
    for (std::size_t p = 0; p < particles.size(); ++p)
      for (int dof = 0; dof < dofs; ++dof)
        if (!particles.is_fixed(p, dof)) map.equation[std::size_t(dofs) * p + std::size_t(dof)] = map.count++;
    return map;
  }
  int at(std::size_t p, int dof) const { return equation[std::size_t(dofs) * p + std::size_t(dof)]; }
};

}  // namespace mpstopo
