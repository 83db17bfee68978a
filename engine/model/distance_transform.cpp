#include "engine/model/distance_transform.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <limits>

namespace mpstopo {
namespace {

// d[q] = min over p of (q - p)^2 + f[p], for q, p in [0, n): the lower envelope of the parabolas
// rooted at (p, f[p]). v and z are work arrays of n and n + 1 entries. The f are whole numbers
// below 2^52, so every intersection is found from exact differences.
void envelope(const double* f, int n, double* d, int* v, double* z) {
  constexpr double infinity = std::numeric_limits<double>::infinity();
  const auto intersection = [f](int q, int p) {
    return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -infinity;
  z[1] = infinity;
  for (int q = 1; q < n; ++q) {
    double s = intersection(q, v[k]);
    while (s <= z[k]) s = intersection(q, v[--k]);
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = infinity;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double t = double(q - v[k]);
    d[q] = t * t + f[v[k]];
  }
}

}  // namespace

std::vector<double> squared_distance_to_marked(const std::vector<char>& marked, int width, int height) {
  const std::size_t w = std::size_t(width), h = std::size_t(height);
  std::vector<double> out(w * h, no_marked_cell);
  if (w == 0 || h == 0) return out;
  // Larger than any squared distance on the grid, small enough that sums with it stay exact.
  const double far = 2.0 * (double(w) * double(w) + double(h) * double(h)) + 1;
  // Columns: the distance along y to the nearest marked cell of the column.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, w, 16), [&](const auto& columns) {
    std::vector<double> f(h), d(h), z(h + 1);
    std::vector<int> v(h);
    for (std::size_t i = columns.begin(); i < columns.end(); ++i) {
      for (std::size_t j = 0; j < h; ++j) f[j] = marked[j * w + i] ? 0.0 : far;
      envelope(f.data(), height, d.data(), v.data(), z.data());
      for (std::size_t j = 0; j < h; ++j) out[j * w + i] = std::min(d[j], far);
    }
  });
  // Rows: combined with the columns' distances.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, h, 8), [&](const auto& rows) {
    std::vector<double> f(w), z(w + 1);
    std::vector<int> v(w);
    for (std::size_t j = rows.begin(); j < rows.end(); ++j) {
      double* row = &out[j * w];
      for (std::size_t i = 0; i < w; ++i) f[i] = row[i];
      envelope(f.data(), width, row, v.data(), z.data());
      for (std::size_t i = 0; i < w; ++i)
        if (row[i] >= far) row[i] = no_marked_cell;
    }
  });
  return out;
}

std::vector<double> squared_distance_to_marked(const std::vector<char>& marked, int width, int height,
                                               int depth) {
  const std::size_t w = std::size_t(width), h = std::size_t(height), d = std::size_t(depth);
  std::vector<double> out(w * h * d, no_marked_cell);
  if (w == 0 || h == 0 || d == 0) return out;
  const double far = 2.0 * (double(w) * double(w) + double(h) * double(h) + double(d) * double(d)) + 1;
  const std::size_t longest = std::max({w, h, d});
  // One pass along an axis: the lines of `count` cells `stride` apart, starting at line_start(l).
  const auto pass = [&](std::size_t lines, std::size_t count, std::size_t stride, auto line_start,
                        bool first) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines, 16), [&](const auto& range) {
      std::vector<double> f(longest), g(longest), z(longest + 1);
      std::vector<int> v(longest);
      for (std::size_t l = range.begin(); l < range.end(); ++l) {
        const std::size_t start = line_start(l);
        for (std::size_t c = 0; c < count; ++c)
          f[c] = first ? (marked[start + c * stride] ? 0.0 : far) : out[start + c * stride];
        envelope(f.data(), int(count), g.data(), v.data(), z.data());
        for (std::size_t c = 0; c < count; ++c) out[start + c * stride] = std::min(g[c], far);
      }
    });
  };
  pass(
      h * d, w, 1, [&](std::size_t l) { return l * w; }, true);  // along x
  pass(
      w * d, h, w, [&](std::size_t l) { return (l / w) * w * h + l % w; }, false);  // along y
  pass(
      w * h, d, w * h, [&](std::size_t l) { return l; }, false);  // along z
  for (double& v : out)
    if (v >= far) v = no_marked_cell;
  return out;
}

}  // namespace mpstopo
