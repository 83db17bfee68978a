#include "engine/model/smooth_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace mpstopo {
namespace {

using Point = std::array<double, 3>;

// The blurred occupancy on a grid of the cells' centres with a margin of empty cells around them.
struct Field {
  long long nx = 0, ny = 0, nz = 0;
  int x0 = 0, y0 = 0, z0 = 0;  // the cell of grid point (0, 0, 0)
  std::vector<double> value;   // [(z ny + y) nx + x]
  std::size_t at(long long x, long long y, long long z) const { return std::size_t((z * ny + y) * nx + x); }
};

Field blurred_occupancy(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                        const std::vector<std::int32_t>& k, double sigma) {
  const int reach = int(std::ceil(3 * sigma));
  const int margin = reach + 2;  // the field is below any level at the grid's faces
  const auto [ilo, ihi] = std::minmax_element(i.begin(), i.end());
  const auto [jlo, jhi] = std::minmax_element(j.begin(), j.end());
  const auto [klo, khi] = std::minmax_element(k.begin(), k.end());
  Field f;
  f.x0 = *ilo - margin, f.y0 = *jlo - margin, f.z0 = *klo - margin;
  f.nx = (long long)*ihi - *ilo + 1 + 2 * margin;
  f.ny = (long long)*jhi - *jlo + 1 + 2 * margin;
  f.nz = (long long)*khi - *klo + 1 + 2 * margin;
  f.value.assign(std::size_t(f.nx * f.ny * f.nz), 0.0);
  for (std::size_t c = 0; c < i.size(); ++c) {
    double& v = f.value[f.at(i[c] - f.x0, j[c] - f.y0, k[c] - f.z0)];
    if (v != 0) throw std::invalid_argument("smooth_surface: a cell listed twice");
    v = 1;
  }
  if (!(sigma > 0)) return f;
  std::vector<double> taps(std::size_t(reach) + 1);
  double sum = 0;
  for (int t = 0; t <= reach; ++t)
    sum += (t == 0 ? 1 : 2) * (taps[std::size_t(t)] = std::exp(-0.5 * t * t / (sigma * sigma)));
  for (double& t : taps) t /= sum;  // a full neighbourhood keeps the value 1
  const std::array<long long, 3> size{f.nx, f.ny, f.nz};
  const std::array<long long, 3> stride{1, f.nx, f.nx * f.ny};
  std::vector<double> out(f.value.size());
  for (int axis = 0; axis < 3; ++axis) {
    std::fill(out.begin(), out.end(), 0.0);
    const long long n = size[std::size_t(axis)], s = stride[std::size_t(axis)];
    for (std::size_t g = 0; g < f.value.size(); ++g) {
      const long long along = ((long long)g / s) % n;
      double v = 0;
      for (long long t = -reach; t <= reach; ++t)
        if (along + t >= 0 && along + t < n)
          v += taps[std::size_t(std::abs(t))] * f.value[std::size_t((long long)g + t * s)];
      out[g] = v;
    }
    f.value.swap(out);
  }
  return f;
}

// The triangles of the level set f = level, and their enclosed volume.
SmoothSurface level_set(const Field& f, double level, double spacing, bool keep_triangles) {
  SmoothSurface out;
  out.level = level;
  const auto point = [&](long long x, long long y, long long z) {
    return Point{(f.x0 + x + 0.5) * spacing, (f.y0 + y + 0.5) * spacing, (f.z0 + z + 0.5) * spacing};
  };
  // The crossing on the edge between grid points a and b, from the lower-numbered end.
  const auto crossing = [&](std::size_t a, const Point& pa, std::size_t b, const Point& pb) {
    if (b < a) return Point{};  // never: the caller orders them
    double t = (level - f.value[a]) / (f.value[b] - f.value[a]);
    t = std::clamp(t, 1e-3, 1 - 1e-3);
    return Point{pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1]), pa[2] + t * (pb[2] - pa[2])};
  };
  const auto add = [&](Point p, Point q, Point r, const Point& inside) {
    const Point u{q[0] - p[0], q[1] - p[1], q[2] - p[2]}, w{r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    Point n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const Point c{(p[0] + q[0] + r[0]) / 3, (p[1] + q[1] + r[1]) / 3, (p[2] + q[2] + r[2]) / 3};
    // Outward: away from the tetrahedron's inside points.
    if (n[0] * (inside[0] - c[0]) + n[1] * (inside[1] - c[1]) + n[2] * (inside[2] - c[2]) > 0) {
      std::swap(q, r);
      for (double& x : n) x = -x;
    }
    out.volume += (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0]) +
                   p[2] * (q[0] * r[1] - q[1] * r[0])) /
                  6;
    if (!keep_triangles) return;
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x /= length;
    out.triangles.push_back({{p, q, r}, n});
  };
  // The six tetrahedra of a cube around its diagonal from corner 0 to corner 7 (corner bits x, y, z).
  constexpr int tets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                              {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (long long z = 0; z + 1 < f.nz; ++z)
    for (long long y = 0; y + 1 < f.ny; ++y)
      for (long long x = 0; x + 1 < f.nx; ++x) {
        std::array<std::size_t, 8> g;
        std::array<Point, 8> p;
        int inside_corners = 0;
        for (int c = 0; c < 8; ++c) {
          const long long cx = x + (c & 1), cy = y + ((c >> 1) & 1), cz = z + ((c >> 2) & 1);
          g[std::size_t(c)] = f.at(cx, cy, cz);
          p[std::size_t(c)] = point(cx, cy, cz);
          inside_corners += f.value[g[std::size_t(c)]] > level;
        }
        if (inside_corners == 0 || inside_corners == 8) continue;
        for (const auto& tet : tets) {
          std::array<int, 4> in{}, out_{};
          int nin = 0, nout = 0;
          for (const int v : tet)
            (f.value[g[std::size_t(v)]] > level ? in[std::size_t(nin++)] : out_[std::size_t(nout++)]) = v;
          if (nin == 0 || nout == 0) continue;
          const auto cross = [&](int a, int b) {
            const std::size_t ga = g[std::size_t(a)], gb = g[std::size_t(b)];
            return ga < gb ? crossing(ga, p[std::size_t(a)], gb, p[std::size_t(b)])
                           : crossing(gb, p[std::size_t(b)], ga, p[std::size_t(a)]);
          };
          Point inside{0, 0, 0};
          for (int m = 0; m < nin; ++m)
            for (int a = 0; a < 3; ++a)
              inside[std::size_t(a)] += p[std::size_t(in[std::size_t(m)])][std::size_t(a)] / nin;
          if (nin == 1) {
            add(cross(in[0], out_[0]), cross(in[0], out_[1]), cross(in[0], out_[2]), inside);
          } else if (nin == 3) {
            add(cross(in[0], out_[0]), cross(in[1], out_[0]), cross(in[2], out_[0]), inside);
          } else {
            // A quadrilateral: its corners in cyclic order around it.
            const Point a = cross(in[0], out_[0]), b = cross(in[0], out_[1]), c = cross(in[1], out_[1]),
                        d = cross(in[1], out_[0]);
            add(a, b, c, inside), add(a, c, d, inside);
          }
        }
      }
  return out;
}

}  // namespace

SmoothSurface smooth_surface(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                             const std::vector<std::int32_t>& k, double spacing, double sigma,
                             double volume_tolerance) {
  if (j.size() != i.size() || k.size() != i.size())
    throw std::invalid_argument("smooth_surface: i, j and k differ in length");
  if (i.empty()) return {};
  const Field f = blurred_occupancy(i, j, k, sigma);
  const double target = double(i.size()) * spacing * spacing * spacing;
  // The enclosed volume falls as the level rises: bisection on the level.
  double lo = 0.02, hi = 0.98, level = 0.5;
  for (int step = 0; step < 40; ++step) {
    level = 0.5 * (lo + hi);
    const double v = level_set(f, level, spacing, false).volume;
    if (std::abs(v - target) <= volume_tolerance * target) break;
    (v > target ? lo : hi) = level;
  }
  return level_set(f, level, spacing, true);
}

}  // namespace mpstopo
