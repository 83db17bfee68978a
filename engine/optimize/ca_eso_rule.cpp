#include "engine/optimize/ca_eso_rule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "engine/model/distance_transform.h"
#include "engine/model/lattice_body.h"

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

double requested_filter_radius(const RuleSettings& rule, const DesignDomain& domain, double spacing) {
  const double width = (domain.imax() - domain.imin() + 1) * spacing;
  const double height = (domain.jmax() - domain.jmin() + 1) * spacing;
  if (domain.dimension() == 3)
    return filter_radius_of(rule, width, std::min(height, (domain.kmax() - domain.kmin() + 1) * spacing));
  return filter_radius_of(rule, width, height);
}

double ca_radius(double initial_radius, double mass_ratio, double target_mass_ratio) {
  if (mass_ratio <= target_mass_ratio) return 1.0;
  const double psi = std::sqrt((mass_ratio - target_mass_ratio) / (1 - target_mass_ratio));
  return std::pow(initial_radius, std::min(psi, 1.0));
}

template <class B>
std::vector<double> design_stress(const B& body, StressAverage average) {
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

// The paper's births: a cell's priority is the highest stress among the particles that call it;
// highest first, ties in the cells' row-major order.
template <class B>
std::vector<std::pair<double, LatticeCell>> births_near_parents(const B& body, const DesignDomain& domain,
                                                                const std::vector<double>& stress,
                                                                double mean, double radius) {
  std::map<LatticeCell, double> calls;
  const int reach = int(std::floor(radius + 1e-9));
  const int reach_k = Lattice<B>::dimension == 3 ? reach : 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (!(stress[q] > mean)) continue;
    const LatticeCell at = cell_of(body, q);
    for (int c = -reach_k; c <= reach_k; ++c)
      for (int b = -reach; b <= reach; ++b)
        for (int a = -reach; a <= reach; ++a) {
          if ((a == 0 && b == 0 && c == 0) || double(a * a + b * b + c * c) > radius * radius + 1e-9)
            continue;
          const LatticeCell cell{at.i + a, at.j + b, at.k + c};
          if (!domain.removable(cell) || find_cell(body, cell) >= 0) continue;
          auto [it, fresh] = calls.try_emplace(cell, stress[q]);
          if (!fresh) it->second = std::max(it->second, stress[q]);
        }
  }
  std::vector<std::pair<double, LatticeCell>> births;
  for (const auto& [cell, s] : calls) births.push_back({s, cell});
  std::stable_sort(births.begin(), births.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  return births;
}

// With the filter: the empty design cells within `radius` cells of a particle above the mean
// (found by the distance transform, so that a wide radius costs no more than a narrow one), born
// as a front that grows from the material: first the candidates that share a face with a
// particle, highest filtered stress of their own cell first, each birth making its candidate
// neighbours candidates too. So the births of a stage are one connected growth of the design
// wherever its stress is highest, at any spacing: the filtered stress varies little over a cell,
// and taken in plain order of it, the births of a fine lattice would scatter over a band of the
// filter's width, most of them cut off from the material. The keys are the running minimum of the
// priorities, so that they fall as the mass control reads them (ties at a cut kept together); the
// order of equal priorities is the cells' row-major order.
template <class B>
std::vector<std::pair<double, LatticeCell>> filtered_births(const B& body, const DesignDomain& domain,
                                                            const std::vector<double>& stress, double mean,
                                                            double radius, const CellField& field) {
  const int width = field.width, height = field.height, depth = field.depth;
  const std::size_t cells = field.cells(), layer = std::size_t(width) * std::size_t(height);
  const auto number = [&](long long ci, long long cj, long long ck) {
    return std::size_t((ck * height + cj) * width + ci);
  };
  const auto cell_at = [&](std::size_t at) {
    return LatticeCell{field.imin + int(at % std::size_t(width)),
                       field.jmin + int(at / std::size_t(width) % std::size_t(height)),
                       field.kmin + int(at / layer)};
  };
  std::vector<char> parent(cells, 0);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const LatticeCell c = cell_of(body, q);
    const long long ci = (long long)c.i - field.imin, cj = (long long)c.j - field.jmin,
                    ck = (long long)c.k - field.kmin;
    if (stress[q] > mean && ci >= 0 && cj >= 0 && ck >= 0 && ci < width && cj < height && ck < depth)
      parent[number(ci, cj, ck)] = 1;
  }
  const std::vector<double> distance = depth == 1 ? squared_distance_to_marked(parent, width, height)
                                                  : squared_distance_to_marked(parent, width, height, depth);
  const double reach = radius * radius + 1e-9;
  // 0: not a candidate, 1: a candidate not yet on the front, 2: on the front or born.
  std::vector<char> state(cells, 0);
  for (std::size_t at = 0; at < cells; ++at) {
    const LatticeCell c = cell_at(at);
    if (distance[at] <= reach && domain.removable(c) && find_cell(body, c) < 0) state[at] = 1;
  }
  // The front: a max-heap of (priority, -cell number), so that equal priorities go in row-major order.
  using Entry = std::pair<double, long long>;
  std::vector<Entry> front;
  constexpr int faces[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int face_count = Lattice<B>::dimension == 2 ? 4 : 6;
  const auto push = [&](std::size_t at) {
    state[at] = 2;
    front.push_back({field.value[at], -(long long)at});
    std::push_heap(front.begin(), front.end());
  };
  for (std::size_t at = 0; at < cells; ++at) {
    if (state[at] != 1) continue;
    const LatticeCell c = cell_at(at);
    for (int f = 0; f < face_count; ++f)
      if (find_cell(body, {c.i + faces[f][0], c.j + faces[f][1], c.k + faces[f][2]}) >= 0) {
        state[at] = 2;
        front.push_back({field.value[at], -(long long)at});
        break;
      }
  }
  std::make_heap(front.begin(), front.end());
  std::vector<std::pair<double, LatticeCell>> births;
  double key = std::numeric_limits<double>::infinity();
  while (!front.empty()) {
    std::pop_heap(front.begin(), front.end());
    const auto [priority, negative_at] = front.back();
    front.pop_back();
    const std::size_t at = std::size_t(-negative_at);
    const long long ci = (long long)(at % std::size_t(width)),
                    cj = (long long)(at / std::size_t(width) % std::size_t(height)),
                    ck = (long long)(at / layer);
    key = std::min(key, priority);
    births.push_back({key, cell_at(at)});
    for (int f = 0; f < face_count; ++f) {
      const long long ni = ci + faces[f][0], nj = cj + faces[f][1], nk = ck + faces[f][2];
      if (ni < 0 || nj < 0 || nk < 0 || ni >= width || nj >= height || nk >= depth) continue;
      const std::size_t next = number(ni, nj, nk);
      if (state[next] == 1) push(next);
    }
  }
  return births;
}

}  // namespace

template <class B>
StageChanges apply_rule(const B& body, const DesignDomain& domain, const std::vector<double>& stress,
                        const StressStatistics& stats, double radius, const MassPlan& plan,
                        const RuleSettings& rule, const std::vector<bool>* kept, const CellField* field) {
  const std::size_t n = body.size();
  StageChanges out;
  out.keep.assign(n, true);
  // Live design particles, lowest stress first; the first removal_candidates of them are below
  // the threshold.
  std::vector<std::pair<double, std::size_t>> removals;
  for (std::size_t q = 0; q < n; ++q)
    if (domain.removable(cell_of(body, q)) && !(kept && (*kept)[q])) removals.push_back({stress[q], q});
  std::sort(removals.begin(), removals.end());
  for (const auto& [s, q] : removals) out.removal_candidates += s < stats.threshold;
  // Birth candidates: empty design cells within rc of a particle above the mean.
  std::vector<std::pair<double, LatticeCell>> births =
      field ? filtered_births(body, domain, stress, stats.mean, radius, *field)
            : births_near_parents(body, domain, stress, stats.mean, radius);
  out.birth_candidates = births.size();

  std::size_t remove = out.removal_candidates, bear = births.size();
  if (field && rule.mass_control == MassControl::none) {
    // As BESO adds only elements above the deletion threshold: a birth outranks every removal.
    bear = std::size_t(std::count_if(births.begin(), births.end(),
                                     [&](const auto& e) { return e.first > stats.threshold; }));
  }
  if (rule.mass_control == MassControl::evolution_rate) {
    const long long current = (long long)plan.current, next = (long long)plan.next;
    long long b = std::min((long long)births.size(), (long long)plan.admission);
    const auto removals_for = [&](long long births_made) {
      return std::clamp(current + births_made - next, 0LL, (long long)removals.size());
    };
    // With the filter a birth's priority is its own cell's stress, which can be lower than that of
    // the particles the stage removes (an empty cell beside a lowly stressed edge): as BESO adds
    // only elements above the deletion threshold, the births stop where they would not outrank
    // every removal. (Without the filter a birth's priority is its parent's stress, above the mean.)
    if (field)
      while (b > 0 && removals_for(b) > 0 &&
             !(births[std::size_t(b - 1)].first > removals[std::size_t(removals_for(b) - 1)].first))
        --b;
    const long long r = removals_for(b);
    remove = cut_keeping_ties(removals, std::size_t(r), [](const auto& e) { return e.first; });
    bear = cut_keeping_ties(births, std::size_t(b), [](const auto& e) { return e.first; });
  }
  for (std::size_t k = 0; k < remove; ++k) out.keep[removals[k].second] = false;
  for (std::size_t k = 0; k < bear; ++k) out.born.push_back(births[k].second);
  return out;
}

template std::vector<double> design_stress(const Body<float, 2>&, StressAverage);
template std::vector<double> design_stress(const Body<double, 2>&, StressAverage);
template StageChanges apply_rule(const Body<float, 2>&, const DesignDomain&, const std::vector<double>&,
                                 const StressStatistics&, double, const MassPlan&, const RuleSettings&,
                                 const std::vector<bool>*, const CellField*);
template StageChanges apply_rule(const Body<double, 2>&, const DesignDomain&, const std::vector<double>&,
                                 const StressStatistics&, double, const MassPlan&, const RuleSettings&,
                                 const std::vector<bool>*, const CellField*);

template std::vector<double> design_stress(const Body<float, 3>&, StressAverage);
template std::vector<double> design_stress(const Body<double, 3>&, StressAverage);
template StageChanges apply_rule(const Body<float, 3>&, const DesignDomain&, const std::vector<double>&,
                                 const StressStatistics&, double, const MassPlan&, const RuleSettings&,
                                 const std::vector<bool>*, const CellField*);
template StageChanges apply_rule(const Body<double, 3>&, const DesignDomain&, const std::vector<double>&,
                                 const StressStatistics&, double, const MassPlan&, const RuleSettings&,
                                 const std::vector<bool>*, const CellField*);

}  // namespace mpstopo
