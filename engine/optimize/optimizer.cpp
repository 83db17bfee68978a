#include "engine/optimize/optimizer.h"

#include <chrono>
#include <cmath>
#include <set>

#include "engine/model/connectivity.h"
#include "engine/model/energy.h"
#include "engine/optimize/topology_change.h"

namespace mpstopo {
namespace {

template <class Real>
std::size_t structural_count(const Body<Real>& body) {
  std::size_t n = 0;
  for (std::size_t p = 0; p < body.size(); ++p)
    n += (body.particles.flags[p] & (fixed_x | fixed_y | fixed_rotation)) ? 0 : 1;
  return n;
}

// The design as a sorted list of cells, hashed (FNV-1a) to recognise a repeat.
template <class Real>
std::uint64_t design_hash(const Body<Real>& body) {
  std::vector<LatticeCell> cells;
  for (std::size_t p = 0; p < body.size(); ++p) cells.push_back({body.particles.i[p], body.particles.j[p]});
  std::sort(cells.begin(), cells.end());
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& c : cells)
    for (const std::uint32_t v : {std::uint32_t(c.i), std::uint32_t(c.j)})
      for (int b = 0; b < 4; ++b) h = (h ^ ((v >> (8 * b)) & 0xFF)) * 1099511628211ull;
  return h;
}

// If the changes would cut a particle that may not be removed (a load, frozen material) off
// every support, fewer removals are tried: the lowest-stressed half, then a quarter, ... then
// none.
template <class Real>
void keep_loads_attached(const Body<Real>& body, const DesignDomain& domain,
                         const std::vector<double>& stress, StageChanges& changes) {
  std::vector<std::size_t> removed;
  for (std::size_t p = 0; p < body.size(); ++p)
    if (!changes.keep[p]) removed.push_back(p);
  std::sort(removed.begin(), removed.end(),
            [&](std::size_t a, std::size_t b) { return stress[a] < stress[b]; });
  for (std::size_t allowed = removed.size();; allowed /= 2) {
    std::vector<bool> keep(body.size(), true);
    for (std::size_t k = 0; k < allowed; ++k) keep[removed[k]] = false;
    Body<Real> trial = body;
    change_topology(trial, keep, changes.born);
    // Connected, not necessarily rigidly: under finite kinematics a prestressed tie may hold a
    // load that a rigidity count calls a hinge. A change that makes a real mechanism fails its
    // solve and is retried with fewer changes.
    const auto reached = connected_to_supports(trial);
    bool attached = true;
    for (std::size_t p = 0; p < trial.size() && attached; ++p)
      attached = reached[p] || domain.removable(trial.particles.i[p], trial.particles.j[p]);
    if (attached || allowed == 0) {
      changes.keep = keep;
      return;
    }
  }
}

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

}  // namespace

template <class Real>
std::size_t remove_unsupported_and_mechanisms(Body<Real>& body, const DesignDomain& domain) {
  std::size_t total = 0;
  for (;;) {
    const auto attached = rigidly_attached(body);
    std::vector<bool> keep(body.size(), true);
    std::size_t drop = 0;
    for (std::size_t p = 0; p < body.size(); ++p)
      if (!attached[p] && domain.removable(body.particles.i[p], body.particles.j[p])) keep[p] = false, ++drop;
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
  std::vector<std::size_t> removed;
  for (std::size_t p = 0; p < all.keep.size(); ++p)
    if (!all.keep[p]) removed.push_back(p);
  std::stable_sort(removed.begin(), removed.end(),
                   [&](std::size_t a, std::size_t b) { return stress[a] < stress[b]; });
  const std::size_t keep_removed = std::size_t(double(removed.size()) * fraction);
  for (std::size_t k = keep_removed; k < removed.size(); ++k) out.keep[removed[k]] = true;
  out.born.resize(std::size_t(double(all.born.size()) * fraction));
  return out;
}

template <class Real>
OptimizeResult optimize(Body<Real>& body, const DesignDomain& domain, const OptimizeSettings& settings,
                        const StaticSettings& solver, const StageObserver<Real>& observer) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const RuleSettings& rule = settings.rule;
  const std::size_t full = domain.structural_cells();
  const std::size_t target = std::size_t(std::llround(rule.target_mass_ratio * double(full)));
  const std::size_t tolerance = std::max<std::size_t>(1, std::size_t(0.002 * double(full)));
  std::set<std::uint64_t> seen_at_target;
  OptimizeResult result;
  result.converged = true;
  remove_unsupported_and_mechanisms(body, domain);
  StaticResult solve = solve_static(body, solver);
  for (int stage = 0;; ++stage) {
    StageRecord rec;
    rec.stage = stage;
    rec.solve_iterations = solve.iterations;
    rec.residual = solve.residual;
    rec.converged = solve.converged;
    const std::size_t current = structural_count(body);
    rec.mass_ratio = double(current) / double(full);
    rec.compliance = load_work(body);
    evaluate_von_mises(body, solver.kinematics);
    const std::vector<double> stress = design_stress(body, rule.stress_average);
    std::vector<bool> design(body.size());
    for (std::size_t p = 0; p < body.size(); ++p)
      design[p] = domain.removable(body.particles.i[p], body.particles.j[p]);
    rec.stress = stress_statistics(stress, design, rule.threshold);
    rec.ca_radius = ca_radius(rule.initial_ca_radius, rec.mass_ratio, rule.target_mass_ratio);

    std::string stop;
    StageChanges changes;
    const bool at_target = (current > target ? current - target : target - current) <= tolerance;
    if (!solve.converged) {
      result.converged = false;
      stop = "solve failed: " + solve.failure;
    } else if (at_target && !seen_at_target.insert(design_hash(body)).second) {
      stop = "repeated";
    } else if (rec.stress.count == 0) {
      stop = "empty";
    } else {
      changes =
          apply_rule(body, domain, stress, rec.stress, rec.ca_radius, plan_mass(current, full, rule), rule);
      keep_loads_attached(body, domain, stress, changes);
      if (at_target && ((changes.removed() == 0 && changes.born.empty()) ||
                        compliance_settled(result.history, rec, settings)))
        stop = "settled";
      else if (stage + 1 >= settings.max_stages)
        stop = "max_stages";
    }
    rec.wall_seconds = seconds();
    if (!stop.empty()) {
      result.history.push_back(rec);
      if (observer) observer(rec, body);
      result.stop_reason = stop;
      break;
    }
    // The next design, solved. If its solve fails (an unstable design under finite kinematics,
    // say), the last solved design is kept and half the changes tried, down to an eighth.
    bool accepted = false;
    std::string failure;
    for (double fraction = 1; fraction >= 0.125 && !accepted; fraction *= 0.5) {
      const StageChanges step = scaled(changes, stress, fraction);
      Body<Real> trial = body;
      change_topology(trial, step.keep, step.born);
      const std::size_t cleaned = remove_unsupported_and_mechanisms(trial, domain);
      const StaticResult trial_solve = solve_static(trial, solver);
      if (trial_solve.converged) {
        rec.removed = step.removed() + cleaned;
        rec.born = step.born.size();
        result.history.push_back(rec);
        if (observer) observer(rec, body);
        body = std::move(trial);
        solve = trial_solve;
        accepted = true;
      } else {
        failure = trial_solve.failure;
        ++result.rejected_steps;
      }
    }
    if (!accepted) {
      result.history.push_back(rec);
      if (observer) observer(rec, body);
      result.stop_reason = "solve failed for every fraction of the next changes (" + failure +
                           "); the last solved design is kept";
      break;
    }
  }
  result.wall_seconds = seconds();
  return result;
}

template OptimizeResult optimize(Body<float>&, const DesignDomain&, const OptimizeSettings&,
                                 const StaticSettings&, const StageObserver<float>&);
template OptimizeResult optimize(Body<double>&, const DesignDomain&, const OptimizeSettings&,
                                 const StaticSettings&, const StageObserver<double>&);
template std::size_t remove_unsupported_and_mechanisms(Body<float>&, const DesignDomain&);
template std::size_t remove_unsupported_and_mechanisms(Body<double>&, const DesignDomain&);

}  // namespace mpstopo
