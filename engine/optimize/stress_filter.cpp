#include "engine/optimize/stress_filter.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "engine/model/lattice_body.h"

namespace mpstopo {

StressFilter::StressFilter(const DesignDomain& domain, double spacing, double radius) : radius_(radius) {
  // A radius under 1.5 l0 averages over little more than the cell itself: no length scale the
  // lattice can hold (the optimiser then runs the rule as published, and says so).
  if (!(spacing > 0) || !(radius >= minimum_radius_cells * spacing)) return;
  const int reach = int(std::floor(1.5 * radius / spacing));
  taps_.resize(std::size_t(reach) + 1);
  for (int t = 0; t <= reach; ++t) {
    const double r = t * spacing / radius;
    taps_[std::size_t(t)] = std::exp(-10.0 / 3.0 * r * r);
  }
  CellField& w = weight_sum_;
  w.imin = domain.imin(), w.jmin = domain.jmin(), w.kmin = domain.kmin();
  w.width = domain.imax() - domain.imin() + 1, w.height = domain.jmax() - domain.jmin() + 1;
  w.depth = domain.kmax() - domain.kmin() + 1;
  in_domain_.assign(w.cells(), 0);
  std::vector<double> mask(in_domain_.size(), 0.0);
  for (int k = 0; k < w.depth; ++k)
    for (int j = 0; j < w.height; ++j)
      for (int i = 0; i < w.width; ++i)
        if (domain.role(w.imin + i, w.jmin + j, w.kmin + k) != CellRole::outside) {
          const std::size_t at =
              (std::size_t(k) * std::size_t(w.height) + std::size_t(j)) * std::size_t(w.width) +
              std::size_t(i);
          in_domain_[at] = 1;
          mask[at] = 1;
        }
  convolve_all(mask);
  w.value = std::move(mask);
}

void StressFilter::convolve_all(std::vector<double>& field) const {
  std::vector<double> other;
  convolve(field, other, 0);
  convolve(other, field, 1);
  if (weight_sum_.depth > 1) {
    convolve(field, other, 2);
    field.swap(other);
  }
}

void StressFilter::convolve(const std::vector<double>& in, std::vector<double>& out, int axis) const {
  const std::size_t width = std::size_t(weight_sum_.width), height = std::size_t(weight_sum_.height);
  const std::size_t depth = std::size_t(weight_sum_.depth), rows = height * depth;
  const long long reach = (long long)taps_.size() - 1;
  out.assign(in.size(), 0.0);
  // Rows (j, k) in parallel; each output value sums its taps from -reach to reach.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 8), [&](const auto& range) {
    for (std::size_t r = range.begin(); r < range.end(); ++r) {
      double* o = &out[r * width];
      if (axis == 0) {
        const double* row = &in[r * width];
        for (std::size_t i = 0; i < width; ++i) {
          const long long lo = std::max(-reach, -(long long)i),
                          hi = std::min(reach, (long long)(width - 1 - i));
          double s = 0;
          for (long long t = lo; t <= hi; ++t) s += taps_[std::size_t(std::abs(t))] * row[(long long)i + t];
          o[i] = s;
        }
        continue;
      }
      // Along y the neighbours of row r are rows r + t in its layer; along z, rows r + t height.
      const std::size_t along = axis == 1 ? r % height : r / height, count = axis == 1 ? height : depth;
      const std::size_t stride = axis == 1 ? 1 : height;
      const long long lo = std::max(-reach, -(long long)along),
                      hi = std::min(reach, (long long)(count - 1 - along));
      for (long long t = lo; t <= hi; ++t) {
        const double w = taps_[std::size_t(std::abs(t))];
        const double* row = &in[std::size_t((long long)r + t * (long long)stride) * width];
        for (std::size_t i = 0; i < width; ++i) o[i] += w * row[i];
      }
    }
  });
}

template <class B>
CellField StressFilter::smooth(const B& body, const std::vector<double>& stress) const {
  CellField f = weight_sum_;
  if (!active()) return f;
  std::vector<double> field(f.value.size(), 0.0);
  for (std::size_t p = 0; p < body.size(); ++p) {
    const LatticeCell c = cell_of(body, p);
    const long long ci = (long long)c.i - f.imin, cj = (long long)c.j - f.jmin, ck = (long long)c.k - f.kmin;
    if (ci < 0 || cj < 0 || ck < 0 || ci >= f.width || cj >= f.height || ck >= f.depth) continue;
    const std::size_t at = std::size_t((ck * f.height + cj) * f.width + ci);
    if (in_domain_[at]) field[at] = stress[p];
  }
  convolve_all(field);
  for (std::size_t c = 0; c < field.size(); ++c)
    f.value[c] = in_domain_[c] && weight_sum_.value[c] > 0 ? field[c] / weight_sum_.value[c] : 0;
  return f;
}

template CellField StressFilter::smooth(const Body<float, 2>&, const std::vector<double>&) const;
template CellField StressFilter::smooth(const Body<double, 2>&, const std::vector<double>&) const;
template CellField StressFilter::smooth(const Body<float, 3>&, const std::vector<double>&) const;
template CellField StressFilter::smooth(const Body<double, 3>&, const std::vector<double>&) const;

}  // namespace mpstopo
