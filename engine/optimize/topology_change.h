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

// Where a born particle starts, from the survivors it bonds to (and, pass by pass, the born ones
// next to them), so that the next solve starts near equilibrium; at rest and zero if it bonds to
// none.
enum class BirthStart {
  // Their mean displacement and rotation: for small kinematics, whose solve does not depend on its
  // start beyond the tolerance, and on the square lattice (SolverPolicy::rigid_births says why).
  mean,
  // The mean of where each of them would carry it by its own rigid motion, u_q + (R_q - I)(X_b -
  // X_q), and their mean rotation. Under finite kinematics the mean is wrong by the rotation
  // times the offset on a turned member's rim; a rigid motion is exact. (The particle rotation is
  // not quite the continuum's near a surface.)
  rigid,
};

// keep[p] false removes particle p; `born` lists empty cells to fill (each at most once), started
// as `start` says. B: a Body of either lattice (engine/model/lattice_body.h).
template <class B>
TopologyChange change_topology(B& body, const std::vector<bool>& keep, std::vector<LatticeCell> born,
                               BirthStart start = BirthStart::mean);

}  // namespace mpstopo
