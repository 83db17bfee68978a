// Compaction between optimisation stages: removed particles and their bonds go, born particles
// and their bonds to live neighbours come, and every column moves with its particle.
//
// Order is kept: the survivors stay in their order, and when they are in row-major lattice
// order (as Body::fill makes them) the born particles are merged in at their row-major place,
// so neighbours stay near each other in memory. Bonds are updated, not rebuilt: a survivor's
// bond to a survivor is renumbered, one to a removed particle dropped, and only empty slots
// are looked up for born neighbours. The surface correction is recomputed.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/model/body.h"
#include "engine/optimize/design_domain.h"

namespace mpstopo {

struct TopologyChange {
  std::vector<std::int32_t> old_to_new;  // -1 for a removed particle
  std::vector<std::size_t> born;         // new indices of the born particles
};

// keep[p] false removes particle p; `born` lists empty cells to fill (each at most once).
// A born particle starts at rest with the mean displacement and rotation of the survivors it
// bonds to (zero if it bonds to none), so the next solve starts near equilibrium.
// B: a Body of either lattice (engine/model/lattice_body.h).
template <class B>
TopologyChange change_topology(B& body, const std::vector<bool>& keep, std::vector<LatticeCell> born);

}  // namespace mpstopo
