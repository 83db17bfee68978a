// The aggregates of the multilevel preconditioners' coarse spaces: points of a lattice (the
// particles, or the nodes of a coarse level) grouped into blocks of factor x factor lattice
// cells (factor^3 on the cubic lattice), and each block split into its parts, the sets of its
// points joined to each other through neighbours inside the block.
//
// Why the split: the coarse space of an aggregate is its rigid motions, which is a good
// approximation of the low-energy motions of a piece of solid, but not of two pieces. A block that
// straddles a hole, or holds two members that touch only at a corner, would tie the members on
// either side to one rigid motion, so that the coarse space could not express their moving
// relative to each other: the design's bending, carried by the block-Jacobi smoother alone. Split,
// each part carries its own rigid motions (README, "Scaling": the stage solves' iterations).
//
// A full lattice, or any block that is one piece, gives the aggregates of plain blocks, numbered
// as they are first met: the preconditioner of a full domain is what it was before parts.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mpstopo {

// The nodes of a level. On the square lattice three dofs each (3 n, 3 n + 1, 3 n + 2: x, y,
// rotation); on the cubic lattice six (6 n .. 6 n + 5: x, y, z, and the rotation about x, y, z).
struct AggregateNodes {
  int dimension = 2;
  std::vector<std::int32_t> i, j, k;  // the block the node is a part of, on its level's block lattice
  std::vector<std::int32_t> part;     // which part of its block (0 for the first met)
  std::vector<double> x, y, z;        // its centroid, about which its rotation turns (z = 0 in 2D)
  std::vector<double> weight;         // particles it stands for (the weights of centroids)
  // Nodes whose points are neighbours (share a face, for particles), as lists:
  // adjacent[adjacent_start[k] .. adjacent_start[k + 1]] for node k, ascending.
  std::vector<std::uint32_t> adjacent_start, adjacent;
  std::size_t size() const { return i.size(); }
  int dofs_per_node() const { return dimension == 3 ? 6 : 3; }
  int parts() const { return part.empty() ? 0 : 1 + *std::max_element(part.begin(), part.end()); }
};

struct LatticePoint {
  int i = 0, j = 0;      // on the lattice being grouped
  double x = 0, y = 0;   // where it is
  double weight = 1;     // of its position in the centroid
  bool included = true;  // false: it joins no aggregate
  int k = 0;             // the cubic lattice's third index and coordinate (0 in 2D)
  double z = 0;
};

struct LatticeAggregates {
  AggregateNodes nodes;                    // (i, j, k) of a node: its block on the block lattice
  std::vector<std::int32_t> aggregate_of;  // each point's aggregate, -1 for a point left out
};

inline int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// nodes.adjacent from each node's list of the nodes joined to it (sorted and made unique here).
inline void set_adjacency(AggregateNodes& nodes, std::vector<std::vector<std::uint32_t>>& joined) {
  nodes.adjacent_start.assign(joined.size() + 1, 0);
  for (std::size_t a = 0; a < joined.size(); ++a) {
    auto& list = joined[a];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    nodes.adjacent_start[a + 1] = nodes.adjacent_start[a] + std::uint32_t(list.size());
  }
  nodes.adjacent.clear();
  nodes.adjacent.reserve(nodes.adjacent_start.back());
  for (const auto& list : joined) nodes.adjacent.insert(nodes.adjacent.end(), list.begin(), list.end());
}

// point_of(k) -> LatticePoint for k = 0 .. n - 1; neighbours_of(k, f) calls f(l) for every point
// l joined to k (the relation must be symmetric). Aggregates are numbered in the order their
// first point comes, each at the weighted centroid of its points; the parts of a block are
// numbered the same way. dimension 3: the blocks are cubes, the points' k and z count.
template <class PointOf, class NeighboursOf>
LatticeAggregates group_into_aggregates(std::size_t n, int factor, PointOf&& point_of,
                                        NeighboursOf&& neighbours_of, int dimension = 2) {
  LatticeAggregates g;
  g.nodes.dimension = dimension;
  g.aggregate_of.assign(n, -1);
  if (n == 0) return g;
  std::vector<std::int32_t> bi(n), bj(n), bk(n);
  std::vector<char> included(n);
  int imin = 0, imax = 0, jmin = 0, jmax = 0, kmin = 0, kmax = 0;
  bool first = true;
  for (std::size_t k = 0; k < n; ++k) {
    const LatticePoint pt = point_of(k);
    included[k] = pt.included;
    bi[k] = floor_div(pt.i, factor), bj[k] = floor_div(pt.j, factor);
    bk[k] = dimension == 3 ? floor_div(pt.k, factor) : 0;
    if (!pt.included) continue;
    if (first) imin = imax = bi[k], jmin = jmax = bj[k], kmin = kmax = bk[k], first = false;
    imin = std::min(imin, bi[k]), imax = std::max(imax, bi[k]);
    jmin = std::min(jmin, bj[k]), jmax = std::max(jmax, bj[k]);
    kmin = std::min(kmin, bk[k]), kmax = std::max(kmax, bk[k]);
  }
  // The parts: union-find over the joins inside a block, each part's root its first point.
  std::vector<std::uint32_t> root(n);
  for (std::size_t k = 0; k < n; ++k) root[k] = std::uint32_t(k);
  const auto find = [&root](std::uint32_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!included[k]) continue;
    neighbours_of(k, [&](std::size_t l) {
      if (l >= n || !included[l] || bi[l] != bi[k] || bj[l] != bj[k] || bk[l] != bk[k]) return;
      const std::uint32_t a = find(std::uint32_t(k)), b = find(std::uint32_t(l));
      if (a != b) root[std::max(a, b)] = std::min(a, b);
    });
  }
  const std::size_t width = std::size_t(imax - imin + 1), height = std::size_t(jmax - jmin + 1),
                    depth = std::size_t(kmax - kmin + 1);
  std::vector<std::int32_t> parts_met(first ? 0 : width * height * depth, 0);
  std::vector<std::int32_t> aggregate_of_root(n, -1);
  AggregateNodes& nodes = g.nodes;
  for (std::size_t k = 0; k < n; ++k) {
    if (!included[k]) continue;
    const LatticePoint pt = point_of(k);
    const std::uint32_t r = find(std::uint32_t(k));
    std::int32_t& a = aggregate_of_root[r];
    if (a < 0) {
      a = std::int32_t(nodes.size());
      nodes.i.push_back(bi[k]);
      nodes.j.push_back(bj[k]);
      nodes.k.push_back(bk[k]);
      const std::size_t block = (std::size_t(bk[k] - kmin) * height + std::size_t(bj[k] - jmin)) * width +
                                std::size_t(bi[k] - imin);
      nodes.part.push_back(parts_met[block]++);
      nodes.x.push_back(0);
      nodes.y.push_back(0);
      nodes.z.push_back(0);
      nodes.weight.push_back(0);
    }
    g.aggregate_of[k] = a;
    nodes.x[std::size_t(a)] += pt.weight * pt.x;
    nodes.y[std::size_t(a)] += pt.weight * pt.y;
    nodes.z[std::size_t(a)] += pt.weight * pt.z;
    nodes.weight[std::size_t(a)] += pt.weight;
  }
  for (std::size_t a = 0; a < nodes.size(); ++a) {
    nodes.x[a] /= nodes.weight[a];
    nodes.y[a] /= nodes.weight[a];
    nodes.z[a] /= nodes.weight[a];
  }
  // The aggregates' own neighbours: two are joined when any of their points are.
  std::vector<std::vector<std::uint32_t>> joined(nodes.size());
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t a = g.aggregate_of[k];
    if (a < 0) continue;
    neighbours_of(k, [&](std::size_t l) {
      const std::int32_t b = l < n ? g.aggregate_of[l] : -1;
      if (b >= 0 && b != a) joined[std::size_t(a)].push_back(std::uint32_t(b));
    });
  }
  set_adjacency(nodes, joined);
  return g;
}

}  // namespace mpstopo
