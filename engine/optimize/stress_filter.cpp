#include "engine/optimize/stress_filter.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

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
  w.imin = domain.imin(), w.jmin = domain.jmin();
  w.width = domain.imax() - domain.imin() + 1, w.height = domain.jmax() - domain.jmin() + 1;
  in_domain_.assign(std::size_t(w.width) * std::size_t(w.height), 0);
  std::vector<double> mask(in_domain_.size(), 0.0), along_x;
  for (int j = 0; j < w.height; ++j)
    for (int i = 0; i < w.width; ++i)
      if (domain.role(w.imin + i, w.jmin + j) != CellRole::outside) {
        in_domain_[std::size_t(j) * std::size_t(w.width) + std::size_t(i)] = 1;
        mask[std::size_t(j) * std::size_t(w.width) + std::size_t(i)] = 1;
      }
  convolve(mask, along_x, true);
  convolve(along_x, w.value, false);
}

void StressFilter::convolve(const std::vector<double>& in, std::vector<double>& out, bool along_x) const {
  const std::size_t width = std::size_t(weight_sum_.width), height = std::size_t(weight_sum_.height);
  const long long reach = (long long)taps_.size() - 1;
  out.assign(in.size(), 0.0);
  // Rows in parallel; each output value sums its taps from -reach to reach.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, height, 8), [&](const auto& rows) {
    for (std::size_t j = rows.begin(); j < rows.end(); ++j) {
      double* o = &out[j * width];
      if (along_x) {
        const double* row = &in[j * width];
        for (std::size_t i = 0; i < width; ++i) {
          const long long lo = std::max(-reach, -(long long)i),
                          hi = std::min(reach, (long long)(width - 1 - i));
          double s = 0;
          for (long long t = lo; t <= hi; ++t) s += taps_[std::size_t(std::abs(t))] * row[(long long)i + t];
          o[i] = s;
        }
      } else {
        const long long lo = std::max(-reach, -(long long)j),
                        hi = std::min(reach, (long long)(height - 1 - j));
        for (long long t = lo; t <= hi; ++t) {
          const double w = taps_[std::size_t(std::abs(t))];
          const double* row = &in[std::size_t((long long)j + t) * width];
          for (std::size_t i = 0; i < width; ++i) o[i] += w * row[i];
        }
      }
    }
  });
}

template <class Real>
CellField StressFilter::smooth(const Body<Real>& body, const std::vector<double>& stress) const {
  CellField f = weight_sum_;
  if (!active()) return f;
  std::vector<double> field(f.value.size(), 0.0), along_x;
  for (std::size_t p = 0; p < body.size(); ++p) {
    const long long ci = (long long)body.particles.i[p] - f.imin,
                    cj = (long long)body.particles.j[p] - f.jmin;
    if (ci < 0 || cj < 0 || ci >= f.width || cj >= f.height) continue;
    const std::size_t at = std::size_t(cj * f.width + ci);
    if (in_domain_[at]) field[at] = stress[p];
  }
  convolve(field, along_x, true);
  convolve(along_x, field, false);
  for (std::size_t c = 0; c < field.size(); ++c)
    f.value[c] = in_domain_[c] && weight_sum_.value[c] > 0 ? field[c] / weight_sum_.value[c] : 0;
  return f;
}

template CellField StressFilter::smooth(const Body<float>&, const std::vector<double>&) const;
template CellField StressFilter::smooth(const Body<double>&, const std::vector<double>&) const;

}  // namespace mpstopo
