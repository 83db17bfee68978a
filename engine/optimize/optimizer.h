// The topology optimiser: CA-ESO stages (engine/optimize/ca_eso_rule.h) on the particle engine.
//
//   stage k: static solve of the current design (warm start from the last equilibrium)
//            -> von Mises (18)-(19) -> statistics and threshold (20)-(21) -> CA radius (22)
//            -> removals and births under the mass control -> compaction
//            -> clean-up: design particles not rigidly attached to the supports (cut off, or
//               hanging on a hinge: engine/model/connectivity.h) are removed
//
// Stopping rule (always terminates):
//   - "settled": the mass is at the target and the rule changes nothing, or (BESO's test) the
//     last ten stages were at the target and the summed compliance of the last five differs
//     from that of the five before by at most compliance_tolerance;
//   - "repeated": the mass is at the target and the design is one already seen at the target
//     (the rule cycles between designs; the current one is kept);
//   - "max_stages": the stage limit;
//   - "solve failed": the design of the next stage could not be solved even with an eighth of
//     the stage's changes (each failure first retries with half the changes from the last
//     solved design, which is what is kept and reported); or the first solve failed.
//   - "empty": nothing is left to remove or bear (no design particle remains).
// "At the target" means within max(1, 0.002 N_full) particles of round(target N_full).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimize_settings.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

struct StageRecord {
  int stage = 0;
  double mass_ratio = 0;
  StressStatistics stress;
  std::size_t removed = 0, born = 0;  // changes decided at this stage (clean-up included)
  double ca_radius = 0;
  long long solve_iterations = 0;
  double residual = 0;
  bool converged = false;
  double wall_seconds = 0;  // since the optimisation started
  double compliance = 0;    // sum of load . u of the solved design
};

struct OptimizeResult {
  std::vector<StageRecord> history;
  std::string stop_reason;
  bool converged = false;  // every stage's solve converged
  int rejected_steps = 0;  // next designs whose solve failed, retried with fewer changes
  double wall_seconds = 0;
};

// Called after each stage's solve, with the solved design (before its changes are applied).
template <class Real>
using StageObserver = std::function<void(const StageRecord&, const Body<Real>&)>;

// Optimises `body` (the full domain, supports and loads applied) in place: on return it holds
// the final design, solved, with its von Mises stress evaluated.
template <class Real>
OptimizeResult optimize(Body<Real>& body, const DesignDomain& domain, const OptimizeSettings& settings,
                        const StaticSettings& solver, const StageObserver<Real>& observer = {});

// Removes the design particles that are not rigidly attached to the supports, until none is
// left. Returns how many it removed.
template <class Real>
std::size_t remove_unsupported_and_mechanisms(Body<Real>& body, const DesignDomain& domain);

}  // namespace mpstopo
