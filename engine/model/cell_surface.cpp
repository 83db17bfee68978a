#include "engine/model/cell_surface.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace mpstopo {
namespace {

using Key = std::uint64_t;

// A lattice vertex (x, y, z), each within 2^20 of zero, as one number.
Key vertex_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t bias = std::int64_t(1) << 20;
  return (Key(x + bias) << 42) | (Key(y + bias) << 21) | Key(z + bias);
}

std::array<std::int64_t, 3> vertex_of(Key key) {
  constexpr std::int64_t bias = std::int64_t(1) << 20;
  constexpr Key mask = (Key(1) << 21) - 1;
  return {std::int64_t(key >> 42) - bias, std::int64_t((key >> 21) & mask) - bias,
          std::int64_t(key & mask) - bias};
}

struct Quad {
  std::size_t cell;
  int face;
  std::array<Key, 4> corner;  // counter-clockwise seen from outside the cell
};

struct Edge {
  Key low, high;
  bool operator==(const Edge&) const = default;
};
struct EdgeHash {
  std::size_t operator()(const Edge& e) const {
    return std::hash<Key>()(e.low * 0x9E3779B97F4A7C15ull ^ e.high);
  }
};

}  // namespace

std::vector<std::uint8_t> surface_faces(std::span<const std::int32_t> i, std::span<const std::int32_t> j,
                                        std::span<const std::int32_t> k) {
  const std::size_t n = i.size();
  if (j.size() != n || k.size() != n)
    throw std::invalid_argument("surface_faces: i, j and k differ in length");
  std::vector<std::uint8_t> faces(n, 0);
  if (n == 0) return faces;
  // (Iterators, not structured bindings: clang 14, the fuzz build's, does not capture those.)
  const auto irange = std::minmax_element(i.begin(), i.end());
  const auto jrange = std::minmax_element(j.begin(), j.end());
  const auto krange = std::minmax_element(k.begin(), k.end());
  const auto ilo = irange.first, ihi = irange.second, jlo = jrange.first, jhi = jrange.second;
  const auto klo = krange.first, khi = krange.second;
  // A grid of the cells' bounding box with a layer of empty cells around it.
  const long long nx = (long long)*ihi - *ilo + 3, ny = (long long)*jhi - *jlo + 3,
                  nz = (long long)*khi - *klo + 3;
  std::vector<char> full(std::size_t(nx * ny * nz), 0);
  const auto at = [&](long long a, long long b, long long c) {
    return std::size_t(((c - *klo + 1) * ny + (b - *jlo + 1)) * nx + (a - *ilo + 1));
  };
  for (std::size_t q = 0; q < n; ++q) {
    char& cell = full[at(i[q], j[q], k[q])];
    if (cell) throw std::invalid_argument("surface_faces: a cell listed twice");
    cell = 1;
  }
  constexpr int step[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (std::size_t q = 0; q < n; ++q)
    for (int d = 0; d < 6; ++d)
      if (!full[at((long long)i[q] + step[d][0], (long long)j[q] + step[d][1], (long long)k[q] + step[d][2])])
        faces[q] |= std::uint8_t(1u << d);
  return faces;
}

CellSurface cell_surface(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                         const std::vector<std::int32_t>& k, double spacing) {
  CellSurface out;
  const std::vector<std::uint8_t> surface = surface_faces(i, j, k);
  const std::size_t n = i.size();
  // The faces between a cell and an empty one.
  std::vector<Quad> quads;
  for (std::size_t c = 0; c < n; ++c)
    for (int d = 0; d < 6; ++d) {
      if (!(surface[c] & (1u << d))) continue;
      const int a = d / 2, b = (a + 1) % 3, e = (a + 2) % 3;
      constexpr int around[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      Quad q{c, d, {}};
      for (int v = 0; v < 4; ++v) {
        const int w = d % 2 ? v : 3 - v;  // the low side's face seen from outside turns the other way
        std::array<std::int64_t, 3> x{i[c], j[c], k[c]};
        x[std::size_t(a)] += d % 2;
        x[std::size_t(b)] += around[w][0];
        x[std::size_t(e)] += around[w][1];
        q.corner[std::size_t(v)] = vertex_key(x[0], x[1], x[2]);
      }
      quads.push_back(q);
    }

  // The edges of four faces: each cell's two faces there get a point of their own in place of the
  // edge's middle, moved split_offset l0 into the cell, so that each cell's side of the edge is two
  // edges of two faces each.
  std::unordered_map<Edge, std::vector<std::array<std::size_t, 3>>, EdgeHash>
      edge_faces;  // -> (quad, v, v + 1)
  edge_faces.reserve(2 * quads.size());
  for (std::size_t q = 0; q < quads.size(); ++q)
    for (int v = 0; v < 4; ++v) {
      const Key a = quads[q].corner[std::size_t(v)], b = quads[q].corner[std::size_t((v + 1) % 4)];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back({q, std::size_t(v), std::size_t((v + 1) % 4)});
    }
  // middle[4 q + v]: the point inserted after corner v of quad q, if its edge to corner v + 1 has one.
  std::unordered_map<std::size_t, std::array<double, 3>> middle;
  for (const auto& [edge, faces] : edge_faces) {
    if (faces.size() == 2) continue;
    if (faces.size() != 4)
      throw std::logic_error("cell_surface: an edge of " + std::to_string(faces.size()) + " faces");
    ++out.split_edges;
    const auto lo = vertex_of(edge.low), hi = vertex_of(edge.high);
    for (const auto& f : faces) {
      const std::size_t c = quads[f[0]].cell;
      std::array<double, 3> m{0.5 * double(lo[0] + hi[0]), 0.5 * double(lo[1] + hi[1]),
                              0.5 * double(lo[2] + hi[2])};
      const std::array<double, 3> towards{i[c] + 0.5 - m[0], j[c] + 0.5 - m[1], k[c] + 0.5 - m[2]};
      const double length =
          std::sqrt(towards[0] * towards[0] + towards[1] * towards[1] + towards[2] * towards[2]);
      for (int a = 0; a < 3; ++a) m[std::size_t(a)] += split_offset * towards[std::size_t(a)] / length;
      middle[4 * f[0] + f[1]] = m;
    }
  }

  const auto position = [&](Key key) {
    const auto v = vertex_of(key);
    return std::array<double, 3>{double(v[0]) * spacing, double(v[1]) * spacing, double(v[2]) * spacing};
  };
  const auto add = [&](const std::array<double, 3>& a, const std::array<double, 3>& b,
                       const std::array<double, 3>& c) {
    const std::array<double, 3> u{b[0] - a[0], b[1] - a[1], b[2] - a[2]},
        w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    std::array<double, 3> normal{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                                 u[0] * w[1] - u[1] * w[0]};
    const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    for (double& x : normal) x /= length;
    out.triangles.push_back({{a, b, c}, normal});
  };
  out.triangles.reserve(2 * quads.size());
  for (std::size_t q = 0; q < quads.size(); ++q) {
    std::vector<std::array<double, 3>> polygon;
    for (int v = 0; v < 4; ++v) {
      polygon.push_back(position(quads[q].corner[std::size_t(v)]));
      if (const auto it = middle.find(4 * q + std::size_t(v)); it != middle.end()) {
        std::array<double, 3> m = it->second;
        for (double& x : m) x *= spacing;
        polygon.push_back(m);
      }
    }
    if (polygon.size() == 4) {
      add(polygon[0], polygon[1], polygon[2]), add(polygon[0], polygon[2], polygon[3]);
      continue;
    }
    // A face with inserted points: a fan from its centre.
    std::array<double, 3> centre{0, 0, 0};
    for (int v = 0; v < 4; ++v) {
      const std::array<double, 3> x = position(quads[q].corner[std::size_t(v)]);
      for (int a = 0; a < 3; ++a) centre[std::size_t(a)] += 0.25 * x[std::size_t(a)];
    }
    for (std::size_t v = 0; v < polygon.size(); ++v)
      add(centre, polygon[v], polygon[(v + 1) % polygon.size()]);
  }
  return out;
}

}  // namespace mpstopo
