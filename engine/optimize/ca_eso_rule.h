// The CA-ESO rule of docs/MODEL.md section 4, (17)-(22), with a mass control.
//
// Per stage: the von Mises stress s_i of every particle; over the live design particles the
// mean s_mean and the spread phi (the standard deviation, or the printed (20), std / sqrt(N));
// the threshold X_cr = s_mean - phi (21). A design particle with s_i < X_cr is a removal
// candidate; a particle with s_i > s_mean makes the empty design cells within rc l0 of it birth
// candidates, rc = rc0^psi, psi = sqrt((MR - MR_end) / (1 - MR_end)) (22), and rc = 1 (the von
// Neumann neighbourhood) once MR <= MR_end.
//
// Mass control. The local rule does not control the mass by itself: it overshoots the target
// and then flips between designs, and once the relative standard deviation exceeds 1 its
// threshold is negative and nothing is removed at all (measured, README "Optimisation"). With
// mass_control = "evolution_rate" (default), as in BESO:
//   - births: the rule's candidates, next to the highest-stressed parents first, at most
//     ER N_full per stage (BESO's admission cap);
//   - removals: as many as bring the mass to N_next, lowest stress first: the rule's candidates
//     (s < X_cr) when they suffice, the next-lowest particles when they do not;
//   - N_next = max(N_target, N - ER N_full) above the target, N_target once there, so the mass
//     falls at the evolution rate and then stays on the target while births and removals swap.
// Ties at a cut are kept together, so a symmetric problem keeps a symmetric design.
// mass_control = "none" applies every candidate of the rule, as printed.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/optimize/design_domain.h"

namespace mpstopo {

enum class ThresholdForm { standard_deviation, printed };
enum class MassControl { evolution_rate, none };
// (19) divides by the bulk number density n0, which makes a surface particle (fewer bonds) look
// less stressed than it is; "local" divides by the particle's own number density instead.
enum class StressAverage { paper, local };

struct RuleSettings {
  double target_mass_ratio = 0.5;
  // rc0 of (22). In units of l0 with no filter (as published); with a filter, in units of the
  // filter radius (engine/optimize/stress_filter.h), so that births reach as far in metres
  // at every spacing.
  double initial_ca_radius = 3;
  // R of the stress filter, in the scene's length unit; 0: none, the rule as published;
  // automatic_filter_radius (the default): 3/40 of the shorter side of the domain's bounding
  // box (filter_radius_of).
  double filter_radius = -1;
  ThresholdForm threshold = ThresholdForm::standard_deviation;
  MassControl mass_control = MassControl::evolution_rate;
  double evolution_rate = 0.02;  // of the structural cells, per stage
  StressAverage stress_average = StressAverage::paper;
  BondVonMises von_mises = BondVonMises::invariant;  // (18)'s form (engine/model/force_evaluator.h)
};

inline constexpr double automatic_filter_radius = -1;

// The filter radius a rule uses on a domain of width x height (its bounding box, in the
// scene's length unit): the rule's own, or for automatic_filter_radius 3/40 of the shorter side.
// A length scale of the part rather than of the lattice, so that refining the lattice draws the
// same design more finely: on the 80 x 50 benchmark cantilevers, 3.75, with which their designs
// keep their holes and cells from spacing 1 to 0.125 (README, "Optimisation": a length scale).
inline double filter_radius_of(const RuleSettings& rule, double width, double height) {
  return rule.filter_radius >= 0 ? rule.filter_radius : 0.075 * std::min(width, height);
}

// The radius a rule's filter asks for on a domain (filter_radius_of its bounding box), in the
// scene's length unit.
double requested_filter_radius(const RuleSettings& rule, const DesignDomain& domain, double spacing);

struct StressStatistics {
  std::size_t count = 0;  // live design particles
  double mean = 0, std = 0;
  double phi = 0;        // the spread used in (21)
  double threshold = 0;  // X_cr
  double relative_std() const { return mean > 0 ? std / mean : 0; }
};

// (20)-(21) over the particles with design[p].
StressStatistics stress_statistics(const std::vector<double>& stress, const std::vector<bool>& design,
                                   ThresholdForm form);

// (22).
double ca_radius(double initial_radius, double mass_ratio, double target_mass_ratio);

// The design stress of every particle: von Mises (18)-(19), with the chosen average. Needs the
// particles' von_mises column evaluated (evaluate_von_mises).
// B: a Body of either lattice (engine/model/lattice_body.h), here and in apply_rule.
template <class B>
std::vector<double> design_stress(const B& body, StressAverage average);

struct StageChanges {
  std::vector<bool> keep;         // per particle
  std::vector<LatticeCell> born;  // cells to fill
  std::size_t removal_candidates = 0, birth_candidates = 0;
  std::size_t removed() const;
};

// Counts of the mass control: the structural particles now, the target, the next aim, and the
// most births a stage may have.
struct MassPlan {
  std::size_t current = 0, target = 0, next = 0, admission = 0;
};
MassPlan plan_mass(std::size_t current, std::size_t structural_cells, const RuleSettings& rule);

// `radius`: how far births reach from a parent, in cells. `field`, if given, is the filtered
// stress of every domain cell (engine/optimize/stress_filter.h; `stress` is then its value at
// the particles): a birth's priority is the field at its cell, where without it it is the
// highest stress of the parents that call it. `kept`, if given, marks particles that may not be
// removed at this stage (the optimiser's guard of the load paths, engine/optimize/optimizer.cpp):
// the rule passes over them as if they were not design particles, and the mass control takes the
// next lowest stresses instead.
template <class B>
StageChanges apply_rule(const B& body, const DesignDomain& domain, const std::vector<double>& stress,
                        const StressStatistics& stats, double radius, const MassPlan& plan,
                        const RuleSettings& rule, const std::vector<bool>* kept = nullptr,
                        const CellField* field = nullptr);

}  // namespace mpstopo
