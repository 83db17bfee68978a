#include "engine/optimize/ca_eso_rule.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace mpstopo {

StressStatistics stress_statistics(const std::vector<double>& stress, const std::vector<bool>& design,
                                   ThresholdForm form) {
  StressStatistics s;
  double sum = 0;
  for (std::size_t p = 0; p < stress.size(); ++p)
    if (design[p]) sum += stress[p], ++s.count;
  if (s.count == 0) return s;
  s.mean = sum / double(s.count);
  double squares = 0;
  for (std::size_t p = 0; p < stress.size(); ++p)
    if (design[p]) squares += (stress[p] - s.mean) * (stress[p] - s.mean);
  s.std = std::sqrt(squares / double(s.count));
  // (20) as printed is (1/N) sqrt(sum (s - mean)^2) = std / sqrt(N).
  s.phi = form == ThresholdForm::standard_deviation ? s.std : std::sqrt(squares) / double(s.count);
  s.threshold = s.mean - s.phi;
  return s;
}

double ca_radius(double initial_radius, double mass_ratio, double target_mass_ratio) {
  if (mass_ratio <= target_mass_ratio) return 1.0;
  const double psi = std::sqrt((mass_ratio - target_mass_ratio) / (1 - target_mass_ratio));
  return std::pow(initial_radius, std::min(psi, 1.0));
}

template <class Real>
std::vector<double> design_stress(const Body<Real>& body, StressAverage average) {
  std::vector<double> s(body.size());
  const auto& stencil = body.stencil();
  for (std::size_t p = 0; p < body.size(); ++p) {
    s[p] = body.particles.von_mises[p];
    if (average == StressAverage::local) {
      double density = 0;  // the particle's own number density n_i
      for (int k = 0; k < stencil.size(); ++k)
        if (body.bonds.has(k, p)) density += stencil.weight(k);
      s[p] = density > 0 ? s[p] * stencil.n0() / density : 0;
    }
  }
  return s;
}

std::size_t StageChanges::removed() const { return std::size_t(std::count(keep.begin(), keep.end(), false)); }

MassPlan plan_mass(std::size_t current, std::size_t structural_cells, const RuleSettings& rule) {
  MassPlan plan;
  plan.current = current;
  plan.target = std::size_t(std::llround(rule.target_mass_ratio * double(structural_cells)));
  const std::size_t step =
      std::max<std::size_t>(1, std::size_t(std::ceil(rule.evolution_rate * double(structural_cells))));
  plan.admission = step;
  if (current > plan.target)
    plan.next = std::max(plan.target, current > step ? current - step : 0);
  else
    plan.next = std::min(plan.target, current + step);
  return plan;
}

namespace {

// The first `count` entries of `sorted` (by key), extended over ties with the last one.
template <class T, class Key>
std::size_t cut_keeping_ties(const std::vector<T>& sorted, std::size_t count, Key key) {
  if (count == 0 || sorted.empty()) return 0;
  count = std::min(count, sorted.size());
  const double last = key(sorted[count - 1]);
  while (count < sorted.size() && std::abs(key(sorted[count]) - last) <= 1e-9 * std::abs(last)) ++count;
  return count;
}

}  // namespace

template <class Real>
StageChanges apply_rule(const Body<Real>& body, const DesignDomain& domain, const std::vector<double>& stress,
                        const StressStatistics& stats, double radius, const MassPlan& plan,
                        const RuleSettings& rule, const std::vector<bool>* kept) {
  const auto& p = body.particles;
  const std::size_t n = body.size();
  StageChanges out;
  out.keep.assign(n, true);
  // Live design particles, lowest stress first; the first removal_candidates of them are below
  // the threshold.
  std::vector<std::pair<double, std::size_t>> removals;
  for (std::size_t q = 0; q < n; ++q)
    if (domain.removable(p.i[q], p.j[q]) && !(kept && (*kept)[q])) removals.push_back({stress[q], q});
  std::sort(removals.begin(), removals.end());
  for (const auto& [s, q] : removals) out.removal_candidates += s < stats.threshold;
  // Birth candidates: empty design cells within rc of a particle above the mean; a cell's
  // priority is the highest stress among the particles that call it.
  std::map<LatticeCell, double> calls;
  const int reach = int(std::floor(radius + 1e-9));
  for (std::size_t q = 0; q < n; ++q) {
    if (!(stress[q] > stats.mean)) continue;
    for (int b = -reach; b <= reach; ++b)
      for (int a = -reach; a <= reach; ++a) {
        if ((a == 0 && b == 0) || double(a * a + b * b) > radius * radius + 1e-9) continue;
        const int ci = p.i[q] + a, cj = p.j[q] + b;
        if (!domain.removable(ci, cj) || body.index.find(ci, cj) >= 0) continue;
        auto [it, fresh] = calls.try_emplace({ci, cj}, stress[q]);
        if (!fresh) it->second = std::max(it->second, stress[q]);
      }
  }
  std::vector<std::pair<double, LatticeCell>> births;
  for (const auto& [cell, s] : calls) births.push_back({s, cell});
  std::stable_sort(births.begin(), births.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  out.birth_candidates = births.size();

  std::size_t remove = out.removal_candidates, bear = births.size();
  if (rule.mass_control == MassControl::evolution_rate) {
    const long long current = (long long)plan.current, next = (long long)plan.next;
    const long long b = std::min((long long)births.size(), (long long)plan.admission);
    const long long r = std::clamp(current + b - next, 0LL, (long long)removals.size());
    remove = cut_keeping_ties(removals, std::size_t(r), [](const auto& e) { return e.first; });
    bear = cut_keeping_ties(births, std::size_t(b), [](const auto& e) { return e.first; });
  }
  for (std::size_t k = 0; k < remove; ++k) out.keep[removals[k].second] = false;
  for (std::size_t k = 0; k < bear; ++k) out.born.push_back(births[k].second);
  return out;
}

template std::vector<double> design_stress(const Body<float>&, StressAverage);
template std::vector<double> design_stress(const Body<double>&, StressAverage);
template StageChanges apply_rule(const Body<float>&, const DesignDomain&, const std::vector<double>&,
                                 const StressStatistics&, double, const MassPlan&, const RuleSettings&,
                                 const std::vector<bool>*);
template StageChanges apply_rule(const Body<double>&, const DesignDomain&, const std::vector<double>&,
                                 const StressStatistics&, double, const MassPlan&, const RuleSettings&,
                                 const std::vector<bool>*);

}  // namespace mpstopo
