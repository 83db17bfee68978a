#include "engine/optimize/optimizer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>

#include "engine/model/checks.h"
#include "engine/model/connectivity.h"
#include "engine/model/energy.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/lattice_body.h"
#include "engine/optimize/design_symmetry.h"
#include "engine/optimize/optimize_settings.h"
#include "engine/optimize/stress_filter.h"
#include "engine/optimize/topology_change.h"
#include "engine/solve/solver_policy.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {
namespace {

// The word of each reason (optimizer.h, the rules).
constexpr std::array<std::pair<StopReason, std::string_view>, 8> stop_words{{
    {StopReason::running, ""},
    {StopReason::settled, "settled"},
    {StopReason::repeated, "repeated"},
    {StopReason::no_better_design, "no better design"},
    {StopReason::max_stages, "max_stages"},
    {StopReason::solve_failed, "solve failed"},
    {StopReason::empty, "empty"},
    {StopReason::interrupted, "interrupted"},
}};

}  // namespace

std::string_view stop_word(StopReason reason) {
  for (const auto& [r, word] : stop_words)
    if (r == reason) return word;
  return "";
}

// Kept between plan() and apply(): valid for the changes it was made of.
template <class Real, int Dimension>
struct PreparedDesign {
  bool valid = false;
  std::vector<bool> keep;
  std::vector<LatticeCell> born;
  std::optional<Body<Real, Dimension>> body;
  TopologyChange change;
  std::vector<bool> attached;  // rigidly_attached of body
};

template <class Real, int Dimension>
struct Optimizer<Real, Dimension>::RuleParts {
  DesignSymmetry symmetry;
  StressFilter filter;
  PreparedDesign<Real, Dimension> prepared;
};

namespace {

// Every particle of the body lies in a cell of the design domain (MPSTOPO_ASSERT only).
template <class B>
bool domain_covers(const DesignDomain& domain, const B& body) {
  for (std::size_t q = 0; q < body.size(); ++q)
    if (domain.role(cell_of(body, q)) == CellRole::outside) return false;
  return true;
}

template <class B>
std::size_t structural_count(const B& body) {
  std::size_t n = 0;
  for (std::size_t p = 0; p < body.size(); ++p) n += is_supported(body, p) ? 0 : 1;
  return n;
}

// The design as a sorted list of cells, hashed (FNV-1a) to recognise a repeat: (i, j) of each cell
// on the square lattice, (i, j, k) on the cubic one.
template <class B>
std::uint64_t design_hash(const B& body) {
  std::vector<LatticeCell> cells;
  for (std::size_t p = 0; p < body.size(); ++p) cells.push_back(cell_of(body, p));
  std::sort(cells.begin(), cells.end());
  std::uint64_t h = 1469598103934665603ull;
  const auto add = [&h](std::uint32_t v) {
    for (int b = 0; b < 4; ++b) h = (h ^ ((v >> (8 * b)) & 0xFF)) * 1099511628211ull;
  };
  for (const auto& c : cells) {
    add(std::uint32_t(c.i)), add(std::uint32_t(c.j));
    if constexpr (Lattice<B>::dimension == 3) add(std::uint32_t(c.k));
  }
  return h;
}

// The particles a change removes (keep[p] false), lowest design stress first, ties in index order.
std::vector<std::size_t> removals_by_stress(const std::vector<bool>& keep,
                                            const std::vector<double>& stress) {
  std::vector<std::size_t> removed;
  for (std::size_t p = 0; p < keep.size(); ++p)
    if (!keep[p]) removed.push_back(p);
  std::stable_sort(removed.begin(), removed.end(),
                   [&](std::size_t a, std::size_t b) { return stress[a] < stress[b]; });
  return removed;
}

// The protected particles (those the rule may not remove: loads, frozen material) that a change
// would leave without a rigid path to the supports, and the particles the clean-up after it would
// take. Both empty if the change is safe.
struct Detachment {
  std::vector<LatticeCell> protected_cut, cleaned;
  bool safe() const { return protected_cut.empty(); }
};

template <class B, class Prepared>
Detachment detachment(const B& body, const DesignDomain& domain, const std::vector<bool>& keep,
                      const std::vector<LatticeCell>& born, BirthStart start, Prepared* prepared = nullptr) {
  Detachment d;
  if (std::all_of(keep.begin(), keep.end(), [](bool k) { return k; })) return d;  // births cut nothing
  B trial = body;
  TopologyChange change = change_topology(trial, keep, born, start);
  // One pass of the rigidity test is the clean-up's outcome: what the clean-up removes was not
  // reached from the supports, and removing it takes no triangle from what was.
  std::vector<bool> attached = rigidly_attached(trial);
  for (std::size_t q = 0; q < trial.size(); ++q)
    if (!attached[q])
      (domain.removable(cell_of(trial, q)) ? d.cleaned : d.protected_cut).push_back(cell_of(trial, q));
  if (prepared && d.safe()) {
    prepared->keep = keep;
    prepared->born = born;
    prepared->body = std::move(trial);
    prepared->change = std::move(change);
    prepared->attached = std::move(attached);
    prepared->valid = true;
  }
  return d;
}

// The rule's changes, made so that they never leave a load or frozen material without a rigid
// path to the supports (decided here, before any solve: a hinge makes the static stiffness
// singular, and a solve that fails on it costs the stage). A cut is mended where it is: the
// particles within the stencil's reach of what the cut would detach (the protected particles and
// the part the clean-up would take with them) are kept at this stage and the rule asked again, so
// that the mass control takes its removals elsewhere; as long as that keeps more each time. If
// the design is still cut, the highest-stressed half of the remaining removals is cancelled, then
// half again, down to none.
// `prepared` receives the compacted design of the changes returned, with its rigidity, when they
// were checked (the next design's compaction and first clean-up pass, done once).
template <class B, class Prepared>
StageChanges safe_changes(const B& body, const DesignDomain& domain, const std::vector<double>& stress,
                          const StressStatistics& stats, double radius, const MassPlan& mass,
                          const RuleSettings& rule, const DesignSymmetry& symmetry, const CellField* field,
                          BirthStart start, Prepared& prepared) {
  std::vector<bool> kept(body.size(), false);
  const int reach = body.stencil().reach();
  const int reach_k = Lattice<B>::dimension == 3 ? reach : 0;
  StageChanges changes;
  for (;;) {
    changes = apply_rule(body, domain, stress, stats, radius, mass, rule, &kept, field);
    symmetry.close(body, domain, changes, &kept);
    const Detachment cut = detachment(body, domain, changes.keep, changes.born, start, &prepared);
    if (cut.safe()) return changes;
    // A kept particle whose mirror image the rule removes would go with it (DesignSymmetry::close):
    // the images are kept too.
    std::size_t more = 0;
    const auto keep = [&](const LatticeCell& c) {
      const std::int32_t q = find_cell(body, c);
      if (q >= 0 && !kept[std::size_t(q)]) kept[std::size_t(q)] = true, ++more;
    };
    for (const auto* cells : {&cut.protected_cut, &cut.cleaned})
      for (const LatticeCell& c : *cells)
        for (int dk = -reach_k; dk <= reach_k; ++dk)
          for (int dj = -reach; dj <= reach; ++dj)
            for (int di = -reach; di <= reach; ++di) {
              const LatticeCell near{c.i + di, c.j + dj, c.k + dk};
              keep(near);
              for (const LatticeCell& m : symmetry.images(near)) keep(m);
            }
    if (more == 0) break;
  }
  const std::vector<std::size_t> removed = removals_by_stress(changes.keep, stress);
  for (std::size_t allowed = removed.size() / 2;; allowed /= 2) {
    StageChanges fewer = changes;
    fewer.keep.assign(body.size(), true);
    for (std::size_t k = 0; k < allowed; ++k) fewer.keep[removed[k]] = false;
    if (allowed == 0) return fewer;  // no removal at all: nothing to close, nothing cut
    symmetry.close(body, domain, fewer, &kept);
    if (detachment(body, domain, fewer.keep, fewer.born, start, &prepared).safe()) return fewer;
  }
}

// The measure of the best design: compliance (the largest case's) times the mass ratio, so that
// designs a particle or two apart in mass compare fairly.
double volume_compliance(const StageRecord& r) { return r.compliance * r.mass_ratio; }

// BESO's convergence test: the last ten stages at the target mass, and the sum of the
// compliance over the last five differs from that over the five before by at most the tolerance.
bool compliance_settled(const std::vector<StageRecord>& history, const StageRecord& now,
                        const OptimizeSettings& s) {
  if (history.size() < 9) return false;
  std::vector<double> c;
  for (std::size_t k = history.size() - 9; k < history.size(); ++k) {
    if (std::abs(history[k].mass_ratio - now.mass_ratio) > 0.01) return false;
    c.push_back(history[k].compliance);
  }
  c.push_back(now.compliance);
  double recent = 0, before = 0;
  for (int k = 0; k < 5; ++k) before += c[std::size_t(k)], recent += c[std::size_t(k + 5)];
  return std::abs(recent - before) <= s.compliance_tolerance * std::abs(recent);
}

// The loads of a case on the body's particles, replacing those it had.
template <class B>
void set_case_loads(B& body, const LoadCase& load_case) {
  constexpr bool solid = Lattice<B>::dimension == 3;
  auto& p = body.particles;
  using Real = typename std::decay_t<decltype(p.load_x)>::value_type;
  std::fill(p.load_x.begin(), p.load_x.end(), Real(0));
  std::fill(p.load_y.begin(), p.load_y.end(), Real(0));
  if constexpr (solid) std::fill(p.load_z.begin(), p.load_z.end(), Real(0));
  for (const CellLoad& l : load_case.loads) {
    const std::int32_t q = find_cell(body, {l.i, l.j, solid ? l.k : 0});
    if (q < 0 || !(p.flags[std::size_t(q)] & Lattice<B>::loaded_flag))
      throw std::invalid_argument("load case " + load_case.name +
                                  ": a load on a cell without a loaded particle");
    p.load_x[std::size_t(q)] += Real(l.x);
    p.load_y[std::size_t(q)] += Real(l.y);
    if constexpr (solid) p.load_z[std::size_t(q)] += Real(l.z);
  }
}

// The von Mises stress the rule ranks: (18)-(19) in the form the rule asks for on the square
// lattice; on the cubic lattice the invariant form, its only one.
template <class Real, int Dimension>
void evaluate_rule_von_mises(Body<Real, Dimension>& body, Kinematics kinematics, BondVonMises form) {
  if (Dimension == 3 && form != BondVonMises::invariant)
    throw std::invalid_argument("RuleSettings::von_mises: only the invariant form on the cubic lattice");
  evaluate_von_mises(body, kinematics, form);
}

}  // namespace

template <class B>
std::size_t remove_unsupported_and_mechanisms(B& body, const DesignDomain& domain,
                                              std::vector<bool> attached) {
  std::size_t total = 0;
  for (bool first = true;; first = false) {
    if (!first || attached.size() != body.size()) attached = rigidly_attached(body);
    std::vector<bool> keep(body.size(), true);
    std::size_t drop = 0;
    for (std::size_t p = 0; p < body.size(); ++p)
      if (!attached[p] && domain.removable(cell_of(body, p))) keep[p] = false, ++drop;
    if (drop == 0) return total;
    change_topology(body, keep, {});
    total += drop;
  }
}

// The changes of a stage, cut to a fraction: the lowest-stressed part of the removals and the
// first (highest-priority) part of the births.
StageChanges scaled(const StageChanges& all, const std::vector<double>& stress, double fraction) {
  if (fraction >= 1) return all;
  StageChanges out = all;
  const std::vector<std::size_t> removed = removals_by_stress(all.keep, stress);
  const std::size_t keep_removed = std::size_t(double(removed.size()) * fraction);
  for (std::size_t k = keep_removed; k < removed.size(); ++k) out.keep[removed[k]] = true;
  out.born.resize(std::size_t(double(all.born.size()) * fraction));
  return out;
}

template <class Real, int Dimension>
Optimizer<Real, Dimension>::Optimizer(BodyType& body, const DesignDomain& domain,
                                      const OptimizeSettings& settings, const StaticSettings& solver,
                                      StageObserver<Real, Dimension> observer)
    : body_(body),
      domain_(domain),
      settings_(settings),
      solver_(solver),
      observer_(std::move(observer)),
      start_(std::chrono::steady_clock::now()) {
  set_target();
  result_.converged = true;
  remove_unsupported_and_mechanisms(body_, domain_);
  if (settings_.load_cases.size() >= 2) {
    set_case_loads(body_, settings_.load_cases[0]);
    for (std::size_t c = 1; c < settings_.load_cases.size(); ++c) {
      other_cases_.push_back(body_);
      set_case_loads(other_cases_.back(), settings_.load_cases[c]);
    }
  }
  solve_ = solve_cases(body_, other_cases_, stage_solver_);
}

template <class Real, int Dimension>
StaticResult Optimizer<Real, Dimension>::solve_cases(BodyType& main, std::vector<BodyType>& others,
                                                     const StaticSettings& solver) const {
  StaticResult all = solve_static(main, solver);
  for (BodyType& other : others) {
    if (!all.converged || all.interrupted) break;
    const StaticResult r = solve_static(other, solver);
    all.iterations += r.iterations, all.krylov_iterations += r.krylov_iterations;
    all.load_steps += r.load_steps, all.direct_fallbacks += r.direct_fallbacks;
    all.wall_seconds += r.wall_seconds;
    all.setup_seconds += r.setup_seconds;
    all.residual = std::max(all.residual, r.residual);
    all.at_working_precision = all.at_working_precision || r.at_working_precision;
    all.interrupted = r.interrupted;
    if (!r.converged) all.converged = false, all.failure = r.failure;
  }
  return all;
}

template <class Real, int Dimension>
Optimizer<Real, Dimension>::Optimizer(BodyType& body, const DesignDomain& domain,
                                      const OptimizeSettings& settings, const StaticSettings& solver,
                                      const OptimizerState<Real, Dimension>& resume,
                                      StageObserver<Real, Dimension> observer)
    : body_(body),
      domain_(domain),
      settings_(settings),
      solver_(solver),
      observer_(std::move(observer)),
      best_(resume.best),
      best_record_(resume.best_record),
      seen_at_target_(resume.seen_at_target.begin(), resume.seen_at_target.end()),
      solve_(resume.solve),
      result_(resume.result),
      stage_(resume.stage),
      start_(std::chrono::steady_clock::now() -
             std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                 std::chrono::duration<double>(resume.result.wall_seconds))) {
  set_target();
  if (settings_.load_cases.size() >= 2)
    throw std::invalid_argument("Optimizer: a run with several load cases cannot be resumed");
}

template <class Real, int Dimension>
void Optimizer<Real, Dimension>::set_target() {
  validate(settings_);
  MPSTOPO_ASSERT(domain_covers(domain_, body_),
                 "a design domain of another body: build it from this body's full domain");
  stage_solver_ = solver_;
  stage_solver_.tolerance = std::max(solver_.tolerance, settings_.stage_tolerance);
  full_ = domain_.structural_cells();
  target_ = std::size_t(std::llround(settings_.rule.target_mass_ratio * double(full_)));
  parts_ = std::make_unique<RuleParts>();
  parts_->symmetry = DesignSymmetry(settings_.symmetry, domain_);
  parts_->filter = StressFilter(domain_, body_.spacing(),
                                requested_filter_radius(settings_.rule, domain_, body_.spacing()));
  tolerance_ = std::max<std::size_t>(1, std::size_t(0.002 * double(full_)));
}

template <class Real, int Dimension>
Optimizer<Real, Dimension>::~Optimizer() = default;

template <class Real, int Dimension>
double Optimizer<Real, Dimension>::filter_radius() const {
  return parts_->filter.active() ? parts_->filter.radius() : 0.0;
}

template <class Real, int Dimension>
BirthStart Optimizer<Real, Dimension>::birth_start() const {
  return solver_.kinematics == Kinematics::finite && solver_policy<Dimension>.rigid_births ? BirthStart::rigid
                                                                                           : BirthStart::mean;
}

template <class Real, int Dimension>
double Optimizer<Real, Dimension>::birth_reach(double ca_radius) const {
  const StressFilter& filter = parts_->filter;
  return filter.active() ? ca_radius * filter.radius() / body_.spacing() : ca_radius;
}

template <class Real, int Dimension>
auto Optimizer<Real, Dimension>::state() const -> OptimizerState<Real, Dimension> {
  OptimizerState<Real, Dimension> s;
  s.best = best_;
  s.best_record = best_record_;
  s.stage = stage_;
  s.seen_at_target.assign(seen_at_target_.begin(), seen_at_target_.end());
  s.solve = solve_;
  s.result = result_;
  s.result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return s;
}

template <class Real, int Dimension>
void Optimizer<Real, Dimension>::evaluate_design(StageRecord& rec) {
  rec.compliance = load_work(body_);
  evaluate_rule_von_mises(body_, solver_.kinematics, settings_.rule.von_mises);
  if (!other_cases_.empty()) {
    // The cases' stresses combined: sigma^2 = sum_k (C_k / C_max) sigma_k^2, where C_k is case k's
    // compliance. sigma^2 is proportional to the distortion energy density, so this is the
    // energy-weighted sum of the cases' sensitivities that BESO uses for several load cases,
    // leaning to the worse cases. (The plain maximum over the cases, tried first, gave a design
    // worse in its worst case than the one for the loads together: tests/test_load_cases.cpp.)
    rec.case_compliance.assign(1, rec.compliance);
    for (BodyType& other : other_cases_) {
      evaluate_rule_von_mises(other, solver_.kinematics, settings_.rule.von_mises);
      rec.case_compliance.push_back(load_work(other));
    }
    rec.compliance = *std::max_element(rec.case_compliance.begin(), rec.case_compliance.end());
    auto& von_mises = body_.particles.von_mises;
    const double w0 = rec.case_compliance[0] / rec.compliance;
    for (std::size_t p = 0; p < body_.size(); ++p) {
      double sum = w0 * double(von_mises[p]) * double(von_mises[p]);
      for (std::size_t c = 1; c < rec.case_compliance.size(); ++c) {
        const double s = double(other_cases_[c - 1].particles.von_mises[p]);
        sum += rec.case_compliance[c] / rec.compliance * s * s;
      }
      von_mises[p] = Real(std::sqrt(sum));
    }
  }
}

template <class Real, int Dimension>
void Optimizer<Real, Dimension>::solve_final_design(StageRecord& rec) {
  if (!(stage_solver_.tolerance > solver_.tolerance) || !solve_.converged || solve_.interrupted) return;
  const StaticResult tight = solve_cases(body_, other_cases_, solver_);
  // A failure here (interrupted, say) keeps the stages' solution, which is converged at their
  // tolerance; the record says which it is.
  if (!tight.converged) return;
  solve_ = tight;
  rec.residual = tight.residual;
  evaluate_design(rec);
}

template <class Real, int Dimension>
void Optimizer<Real, Dimension>::remember_if_best(const StageRecord& rec) {
  if (best_record_.stage >= 0 && !(volume_compliance(rec) < volume_compliance(best_record_))) return;
  best_ = body_.particles;
  best_cases_.clear();
  for (const BodyType& other : other_cases_) best_cases_.push_back(other.particles);
  best_record_ = rec;
}

template <class Real, int Dimension>
void Optimizer<Real, Dimension>::restore_best() {
  body_.particles = best_;
  body_.rebuild_bonds();
  for (std::size_t c = 0; c < other_cases_.size() && c < best_cases_.size(); ++c) {
    other_cases_[c].particles = best_cases_[c];
    other_cases_[c].rebuild_bonds();
  }
  // The best design was solved at its stage (at the stages' tolerance).
  solve_.converged = best_record_.converged;
  solve_.interrupted = false;
  solve_.residual = best_record_.residual;
}

template <class Real, int Dimension>
StagePlan Optimizer<Real, Dimension>::plan() {
  const RuleSettings& rule = settings_.rule;
  StagePlan plan;
  StageRecord& rec = plan.record;
  rec.stage = stage_;
  rec.solve_iterations = solve_.iterations;
  rec.krylov_iterations = solve_.krylov_iterations;
  rec.load_steps = solve_.load_steps;
  rec.solve_seconds = solve_.wall_seconds;
  rec.residual = solve_.residual;
  rec.converged = solve_.converged;
  const std::size_t current = structural_count(body_);
  rec.mass_ratio = double(current) / double(full_);
  const auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  const auto stresses_start = std::chrono::steady_clock::now();
  evaluate_design(rec);
  plan.stress = design_stress(body_, rule.stress_average);
  parts_->symmetry.average(body_, plan.stress);
  if (parts_->filter.active()) {
    plan.field = parts_->filter.smooth(body_, plan.stress);
    for (std::size_t p = 0; p < body_.size(); ++p) plan.stress[p] = plan.field.at(cell_of(body_, p));
  }
  std::vector<bool> design(body_.size());
  for (std::size_t p = 0; p < body_.size(); ++p) design[p] = domain_.removable(cell_of(body_, p));
  rec.stress = stress_statistics(plan.stress, design, rule.threshold);
  rec.ca_radius = ca_radius(rule.initial_ca_radius, rec.mass_ratio, rule.target_mass_ratio);
  rec.times.stresses = since(stresses_start);
  const auto rule_start = std::chrono::steady_clock::now();

  const bool at_target = (current > target_ ? current - target_ : target_ - current) <= tolerance_;
  if (solve_.interrupted) {
    plan.stop = StopReason::interrupted;
  } else if (!solve_.converged) {
    plan.stop = StopReason::solve_failed;
    plan.stop_detail = solve_.failure;
  } else if (at_target && seen_at_target_.count(design_hash(body_))) {
    plan.stop = StopReason::repeated;
  } else if (rec.stress.count == 0) {
    plan.stop = StopReason::empty;
  } else {
    PreparedDesign<Real, Dimension>& prepared = parts_->prepared;
    prepared.valid = false;
    plan.changes = safe_changes(body_, domain_, plan.stress, rec.stress, birth_reach(rec.ca_radius),
                                plan_mass(current, full_, rule), rule, parts_->symmetry,
                                parts_->filter.active() ? &plan.field : nullptr, birth_start(), prepared);
    // The design checked last is that of the changes returned only if they came from the check.
    if (prepared.valid && (prepared.keep != plan.changes.keep || prepared.born != plan.changes.born))
      prepared.valid = false;
    if (at_target && ((plan.changes.removed() == 0 && plan.changes.born.empty()) ||
                      compliance_settled(result_.history, rec, settings_)))
      plan.stop = StopReason::settled;
    else if (settings_.final_design == FinalDesign::best && at_target && best_record_.stage >= 0 &&
             !(volume_compliance(rec) < volume_compliance(best_record_)) &&
             rec.stage - best_record_.stage >= settings_.stall_stages)
      plan.stop = StopReason::no_better_design;
    else if (stage_ + 1 >= settings_.max_stages)
      plan.stop = StopReason::max_stages;
  }
  rec.times.rule = since(rule_start);
  rec.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return plan;
}

template <class Real, int Dimension>
auto Optimizer<Real, Dimension>::next_design(const StagePlan& plan, double fraction,
                                             std::size_t* cleaned) const -> BodyType {
  return changed(scaled(plan.changes, plan.stress, fraction), cleaned);
}

template <class Real, int Dimension>
auto Optimizer<Real, Dimension>::changed(const BodyType& from, const StageChanges& step, std::size_t* cleaned,
                                         StageTimes* times, PreparedDesign<Real, Dimension>* prepared) const
    -> BodyType {
  const auto start = std::chrono::steady_clock::now();
  std::optional<BodyType> made;
  TopologyChange change;
  std::vector<bool> attached;
  if (prepared && prepared->valid && prepared->keep == step.keep && prepared->born == step.born) {
    // Compacted and tested for rigidity when the rule checked these changes.
    made = std::move(prepared->body);
    change = std::move(prepared->change);
    attached = std::move(prepared->attached);
    prepared->valid = false;
  } else {
    made = from;
    change = change_topology(*made, step.keep, step.born, birth_start());
  }
  BodyType& next = *made;
  for (const std::size_t q : change.born) next.particles.birth_stage[q] = std::int32_t(stage_ + 1);
  const auto compacted = std::chrono::steady_clock::now();
  const std::size_t removed = remove_unsupported_and_mechanisms(next, domain_, std::move(attached));
  if (cleaned) *cleaned = removed;
  if (times) {
    times->compaction += std::chrono::duration<double>(compacted - start).count();
    times->cleanup += std::chrono::duration<double>(std::chrono::steady_clock::now() - compacted).count();
  }
  return std::move(next);
}

template <class Real, int Dimension>
void Optimizer<Real, Dimension>::apply(const StagePlan& plan) {
  if (finished_) return;
  StageRecord rec = plan.record;
  const auto finish = [&](StopReason reason, const std::string& detail = {}) {
    // The run ends on the best design at the target, if it was an earlier stage's; the last
    // stage keeps its record as the rule made it.
    const bool interrupted = reason == StopReason::interrupted;
    const bool earlier_best = !interrupted && best_record_.stage >= 0 && best_record_.stage != rec.stage;
    if (!interrupted && !earlier_best) solve_final_design(rec);
    result_.history.push_back(rec);
    if (observer_) observer_(rec, body_);
    result_.design = rec;
    if (earlier_best) {
      restore_best();
      result_.design = best_record_;
      solve_final_design(result_.design);
    }
    result_.stop = reason;
    result_.stop_reason = std::string(stop_word(reason)) + (detail.empty() ? "" : ": " + detail);
    result_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    finished_ = true;
  };
  if (!rec.converged) result_.converged = false;
  // A design seen at the target is remembered when its stage is applied, so that planning the
  // same stage twice gives the same plan.
  const std::size_t current = structural_count(body_);
  if ((current > target_ ? current - target_ : target_ - current) <= tolerance_) {
    seen_at_target_.insert(design_hash(body_));
    if (settings_.final_design == FinalDesign::best && rec.converged && !solve_.interrupted)
      remember_if_best(rec);
  }
  if (plan.stop != StopReason::running) return finish(plan.stop, plan.stop_detail);
  // The next design, solved. If its solve fails (an unstable design under finite kinematics,
  // say), the last solved design is kept and half the changes tried, down to an eighth.
  std::string failure;
  for (double fraction = 1; fraction >= 0.125; fraction *= 0.5) {
    const StageChanges step = scaled(plan.changes, plan.stress, fraction);
    std::size_t cleaned = 0;
    BodyType trial = changed(body_, step, &cleaned, &rec.times, &parts_->prepared);
    std::vector<BodyType> trial_cases;
    for (const BodyType& other : other_cases_)
      trial_cases.push_back(changed(other, step, nullptr, &rec.times));
    const StaticResult trial_solve = solve_cases(trial, trial_cases, stage_solver_);
    rec.times.solve_setup += trial_solve.setup_seconds;
    rec.times.solve_rest += trial_solve.wall_seconds - trial_solve.setup_seconds;
    if (trial_solve.interrupted) return finish(StopReason::interrupted);
    if (trial_solve.converged) {
      rec.removed = step.removed() + cleaned;
      rec.born = step.born.size();
      result_.history.push_back(rec);
      if (observer_) observer_(rec, body_);
      body_ = std::move(trial);
      other_cases_ = std::move(trial_cases);
      solve_ = trial_solve;
      ++stage_;
      return;
    }
    failure = trial_solve.failure;
    ++result_.rejected_steps;
  }
  finish(StopReason::solve_failed,
         "for every fraction of the next changes (" + failure + "); the last solved design is kept");
}

namespace {

template <class Real, int Dimension>
OptimizeResult optimize_body(Body<Real, Dimension>& body, const DesignDomain& domain,
                             const OptimizeSettings& settings, const StaticSettings& solver,
                             const StageObserver<Real, Dimension>& observer) {
  Optimizer<Real, Dimension> run(body, domain, settings, solver, observer);
  while (!run.finished()) run.apply(run.plan());
  return run.result();
}

}  // namespace

template <class Real>
OptimizeResult optimize(Body<Real, 2>& body, const DesignDomain& domain, const OptimizeSettings& settings,
                        const StaticSettings& solver, const StageObserver<Real>& observer) {
  return optimize_body<Real, 2>(body, domain, settings, solver, observer);
}
template <class Real>
OptimizeResult optimize(Body<Real, 3>& body, const DesignDomain& domain, const OptimizeSettings& settings,
                        const StaticSettings& solver, const StageObserver<Real, 3>& observer) {
  return optimize_body<Real, 3>(body, domain, settings, solver, observer);
}

template class Optimizer<float>;
template class Optimizer<double>;
template class Optimizer<float, 3>;
template class Optimizer<double, 3>;
template OptimizeResult optimize(Body<float, 2>&, const DesignDomain&, const OptimizeSettings&,
                                 const StaticSettings&, const StageObserver<float>&);
template OptimizeResult optimize(Body<double, 2>&, const DesignDomain&, const OptimizeSettings&,
                                 const StaticSettings&, const StageObserver<double>&);
template OptimizeResult optimize(Body<float, 3>&, const DesignDomain&, const OptimizeSettings&,
                                 const StaticSettings&, const StageObserver<float, 3>&);
template OptimizeResult optimize(Body<double, 3>&, const DesignDomain&, const OptimizeSettings&,
                                 const StaticSettings&, const StageObserver<double, 3>&);
template std::size_t remove_unsupported_and_mechanisms(Body<float, 2>&, const DesignDomain&,
                                                       std::vector<bool>);
template std::size_t remove_unsupported_and_mechanisms(Body<double, 2>&, const DesignDomain&,
                                                       std::vector<bool>);
template std::size_t remove_unsupported_and_mechanisms(Body<float, 3>&, const DesignDomain&,
                                                       std::vector<bool>);
template std::size_t remove_unsupported_and_mechanisms(Body<double, 3>&, const DesignDomain&,
                                                       std::vector<bool>);

}  // namespace mpstopo
