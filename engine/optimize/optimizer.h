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
//   - "no better design": ten stages at the target have not bettered the best design
//     (final_design = best);
//   - "max_stages": the stage limit;
//   - "solve failed": the design of the next stage could not be solved even with an eighth of
//     the stage's changes (each failure first retries with half the changes from the last
//     solved design, which is what is kept and reported); or the first solve failed.
//   - "empty": nothing is left to remove or bear (no design particle remains).
//   - "interrupted": the solver settings' interrupt flag was set during a solve (the last
//     solved design is kept; a run resumed from the last state() goes on as if never stopped).
// Each is a StopReason (below), the word in quotes its stop_word: the word that summary.json, the
// messages and the checkpoint carry.
// "At the target" means within max(1, 0.002 N_full) particles of round(target N_full).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model/body.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimize_settings.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

// Why an optimisation stops: one value a rule of the list above.
enum class StopReason {
  running,           // not stopped (yet)
  settled,           // at the target, and the rule changes nothing or the compliance settled
  repeated,          // at the target, a design already seen there
  no_better_design,  // ten stages at the target have not bettered the best design
  max_stages,        // the stage limit
  solve_failed,      // the first solve, or the next design's at every fraction of its changes
  empty,             // no design particle remains
  interrupted,       // the solver settings' interrupt flag was set during a solve
};

// "settled", "repeated", "no better design", "max_stages", "solve failed", "empty",
// "interrupted" ("" for running).
std::string_view stop_word(StopReason reason);

// Where a stage's time went, s of wall clock: what the optimiser did between one stage's solved
// design and the next's (the files are the program's, summary.json's phases).
struct StageTimes {
  double stresses = 0;     // von Mises, the rule's stress field and its statistics
  double rule = 0;         // the CA-ESO changes, their safety checks and the stopping test
  double compaction = 0;   // particles removed and born, bonds rebuilt (change_topology)
  double cleanup = 0;      // unsupported pieces and mechanisms removed
  double solve_setup = 0;  // the next design's solve: preconditioners and factorisations
  double solve_rest = 0;   // ... and the rest of it: Krylov iterations, force evaluations
};

struct StageRecord {
  int stage = 0;
  double mass_ratio = 0;
  StressStatistics stress;
  std::size_t removed = 0, born = 0;  // changes decided at this stage (clean-up included)
  double ca_radius = 0;
  long long solve_iterations = 0;  // of the design's solve: Newton iterations (or relaxation steps)
  long long krylov_iterations = 0;
  int load_steps = 0;
  double solve_seconds = 0;
  StageTimes times;
  double residual = 0;
  bool converged = false;
  double wall_seconds = 0;  // since the optimisation started
  double compliance = 0;    // sum of load . u of the solved design; the largest over the load cases
  std::vector<double> case_compliance;  // of each load case, when there are several
};

// A record of no stage (stage -1): "none yet".
inline StageRecord no_stage_record() {
  StageRecord r;
  r.stage = -1;
  return r;
}

struct OptimizeResult {
  std::vector<StageRecord> history;  // every stage the rule made, as it made it
  // The design the run ends on: the best at the target mass, by volume-normalised compliance
  // (compliance x mass ratio), solved again to the scene's tolerance; the last stage's design
  // when none reached the target. Its record is the stage's, with the final solve's compliance,
  // stresses and residual.
  StageRecord design;
  StopReason stop = StopReason::running;
  std::string stop_reason;  // stop_word(stop), and for solve_failed what failed
  bool converged = false;   // every stage's solve converged
  int rejected_steps = 0;   // next designs whose solve failed, retried with fewer changes
  double wall_seconds = 0;
};

// Everything an optimisation carries from one stage to the next besides its design (the body):
// with the body it resumes the run exactly where state() was taken, to the bit. Dimension 2: the
// square lattice, 3: the cubic lattice, here and below.
template <class Real, int Dimension = 2>
struct OptimizerState {
  int stage = 0;                              // the next stage to plan
  std::vector<std::uint64_t> seen_at_target;  // designs met at the target mass (sorted hashes)
  StaticResult solve;                         // of the current design
  OptimizeResult result;                      // the stages so far
  // The best design at the target so far, its particles and the record of its stage (stage < 0:
  // none yet).
  Particles<Real, Dimension> best;
  StageRecord best_record = no_stage_record();
};

// Called once per stage, with the stage's record and the solved design it was planned on
// (before its changes are applied).
template <class Real, int Dimension = 2>
using StageObserver = std::function<void(const StageRecord&, const Body<Real, Dimension>&)>;

// The next design as the rule's safety check compacted it (engine/optimize/optimizer.cpp).
enum class BirthStart;  // engine/optimize/topology_change.h
template <class Real, int Dimension>
struct PreparedDesign;

// The first half of a stage: what the rule makes of the solved current design.
struct StagePlan {
  StageRecord record;          // the design's statistics (removed and born are filled by apply)
  std::vector<double> stress;  // design stress per particle, (18)-(19), filtered if there is a filter
  CellField field;             // the filtered stress of every domain cell (empty without a filter)
  StageChanges changes;        // removals and births under the mass control (none if stopping)
  StopReason stop = StopReason::running;  // why the optimisation stops at this stage, if it does
  std::string stop_detail;                // what failed, for StopReason::solve_failed
};

// The optimiser, stage by stage, for a caller that wants to see or time the halves of a stage
// (the benchmark, the tests, an embedding code):
//
//   Optimizer<double> run(body, domain, settings, solver, observer);
//   while (!run.finished()) run.apply(run.plan());
//
// is what optimize() does. The body is optimised in place: it always holds the last solved
// design, and on return from the last apply() the final design with its von Mises stress.
template <class Real, int Dimension = 2>
class Optimizer {
 public:
  using BodyType = Body<Real, Dimension>;

  // `body`: the full domain with supports and loads applied. Removes what is not rigidly
  // attached to the supports and solves the first design.
  Optimizer(BodyType& body, const DesignDomain& domain, const OptimizeSettings& settings,
            const StaticSettings& solver, StageObserver<Real, Dimension> observer = {});
  // Resumes a run of the same domain and settings from its state(): `body` holds the design it
  // had then (all its columns, bonds rebuilt). Nothing is solved: the run goes on as if it had
  // never stopped. Not for several load cases (their equilibria are not in the state): throws
  // std::invalid_argument.
  Optimizer(BodyType& body, const DesignDomain& domain, const OptimizeSettings& settings,
            const StaticSettings& solver, const OptimizerState<Real, Dimension>& resume,
            StageObserver<Real, Dimension> observer = {});
  ~Optimizer();

  // The statistics of the current (solved) design, the CA radius, the rule's changes and the
  // stopping test. Leaves the design as it is (evaluates its von Mises stress; with several load
  // cases, the cases' combination that drives the rule).
  StagePlan plan();
  // The design of the next stage without solving it: the plan's changes cut to `fraction` (the
  // lowest-stressed removals, the first births), compacted, and cleaned up. `cleaned` receives
  // how many particles the clean-up removed.
  BodyType next_design(const StagePlan& plan, double fraction, std::size_t* cleaned = nullptr) const;
  // Ends the stage: records it and, unless the plan stops, moves to the next design, solved. If
  // that solve fails, the current design is kept and half the changes tried, down to an eighth;
  // if every fraction fails the optimisation stops. Calls the observer once.
  void apply(const StagePlan& plan);

  // What resumes the run between stages (after an apply that did not finish it). Its result's
  // wall_seconds is the time spent so far, which a resumed run goes on from.
  OptimizerState<Real, Dimension> state() const;

  bool finished() const { return finished_; }
  // The stress filter's radius R in the scene's length unit (0: none), the rule's own or the
  // automatic one of the domain (filter_radius_of).
  double filter_radius() const;
  const OptimizeResult& result() const { return result_; }
  const BodyType& body() const { return body_; }

 private:
  BodyType& body_;
  const DesignDomain& domain_;
  OptimizeSettings settings_;
  StaticSettings solver_;
  // solver_ at the stages' tolerance, max(scene's, OptimizeSettings::stage_tolerance).
  StaticSettings stage_solver_;
  StageObserver<Real, Dimension> observer_;
  std::size_t full_ = 0, target_ = 0, tolerance_ = 0;
  // What the rule keeps from stage to stage and a caller never sees (engine/optimize/optimizer.cpp):
  // the design's symmetry, the stress filter, and the next design as the rule's safety check
  // compacted it between plan() and apply(), so that a stage compacts and tests it once.
  struct RuleParts;
  std::unique_ptr<RuleParts> parts_;
  // How far births reach, in cells, for the CA radius rc of (22): rc l0, or with a filter rc R.
  double birth_reach(double ca_radius) const;
  // Where born particles start (engine/optimize/topology_change.h): by their neighbours' rigid
  // motion under finite kinematics where the lattice's policy says so (SolverPolicy::rigid_births),
  // else at their mean.
  BirthStart birth_start() const;
  // The settings checked; full_, target_, tolerance_ and the rule's parts from them and the domain.
  void set_target();
  // The current design with `step` applied, compacted and cleaned up; `cleaned` receives how
  // many particles the clean-up removed.
  BodyType changed(const StageChanges& step, std::size_t* cleaned, StageTimes* times = nullptr) const {
    return changed(body_, step, cleaned, times);
  }
  // The same of another copy of the design (a load case's); with `prepared` (the design the rule
  // compacted when it checked these changes), from it.
  BodyType changed(const BodyType& from, const StageChanges& step, std::size_t* cleaned,
                   StageTimes* times = nullptr, PreparedDesign<Real, Dimension>* prepared = nullptr) const;

  // The load cases after the first (whose loads body_ carries), each a copy of the design with
  // its own loads and equilibrium; changed with body_ at every stage. Empty for one case.
  std::vector<BodyType> other_cases_;
  // Solves `main` and `others` (the next design of every case); the result of all of them.
  StaticResult solve_cases(BodyType& main, std::vector<BodyType>& others, const StaticSettings& solver) const;
  // The solved design's compliance and von Mises stress into rec and the body (with several load
  // cases, their combination that drives the rule).
  void evaluate_design(StageRecord& rec);
  // The last design solved again to the scene's tolerance, when the stages' was looser.
  void solve_final_design(StageRecord& rec);

  // The best design at the target (engine/optimize/optimizer.cpp, "best"): its particles and
  // those of the other load cases, and its stage's record; best_record_.stage < 0 before one.
  Particles<Real, Dimension> best_;
  std::vector<Particles<Real, Dimension>> best_cases_;
  StageRecord best_record_ = no_stage_record();
  // Remembers the current design (planned as `rec`) if it is at the target and better than the best.
  void remember_if_best(const StageRecord& rec);
  // The best design restored into the body (and the other cases) at the end of the run.
  void restore_best();

  std::set<std::uint64_t> seen_at_target_;
  StaticResult solve_;  // of the current design
  OptimizeResult result_;
  int stage_ = 0;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

extern template class Optimizer<float>;
extern template class Optimizer<double>;
extern template class Optimizer<float, 3>;
extern template class Optimizer<double, 3>;

// Optimises `body` (the full domain, supports and loads applied) in place: on return it holds
// the final design, solved, with its von Mises stress evaluated.
template <class Real>
OptimizeResult optimize(Body<Real, 2>& body, const DesignDomain& domain, const OptimizeSettings& settings,
                        const StaticSettings& solver, const StageObserver<Real>& observer = {});
// The same on the cubic lattice.
template <class Real>
OptimizeResult optimize(Body<Real, 3>& body, const DesignDomain& domain, const OptimizeSettings& settings,
                        const StaticSettings& solver, const StageObserver<Real, 3>& observer = {});

// Removes the design particles that are not rigidly attached to the supports, until none is
// left. Returns how many it removed. `attached`, if it is of the body's size, is rigidly_attached
// of the body as it is (found already).
// B: a Body of either lattice.
template <class B>
std::size_t remove_unsupported_and_mechanisms(B& body, const DesignDomain& domain,
                                              std::vector<bool> attached = {});

}  // namespace mpstopo
