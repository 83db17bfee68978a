#include "engine/model/connectivity.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <stdexcept>

#include "engine/model/force_evaluator.h"
#include "engine/model/lattice_body.h"

namespace mpstopo {

template <class B>
std::vector<bool> connected_to_supports(const B& body) {
  const std::size_t n = body.size();
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> stack;
  for (std::size_t p = 0; p < n; ++p)
    if (is_supported(body, p)) reached[p] = true, stack.push_back(p);
  while (!stack.empty()) {
    const std::size_t p = stack.back();
    stack.pop_back();
    for (int k = 0; k < body.bonds.slots; ++k) {
      if (!body.bonds.has(k, p)) continue;
      const std::size_t q = std::size_t(body.bonds.at(k, p));
      if (!reached[q]) reached[q] = true, stack.push_back(q);
    }
  }
  return reached;
}

template <class B>
std::vector<bool> joined_through_faces(const B& body) {
  const std::size_t n = body.size();
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> stack;
  for (std::size_t q = 0; q < n; ++q)
    if (is_supported(body, q)) reached[q] = true, stack.push_back(q);
  constexpr int faces[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int face_count = Lattice<B>::dimension == 2 ? 4 : 6;
  while (!stack.empty()) {
    const std::size_t q = stack.back();
    stack.pop_back();
    const LatticeCell c = cell_of(body, q);
    for (int f = 0; f < face_count; ++f) {
      const std::int32_t r = find_cell(body, {c.i + faces[f][0], c.j + faces[f][1], c.k + faces[f][2]});
      if (r >= 0 && !reached[std::size_t(r)]) reached[std::size_t(r)] = true, stack.push_back(std::size_t(r));
    }
  }
  return reached;
}

template <class B>
DesignConnectivity design_connectivity(const B& body) {
  DesignConnectivity c;
  const auto joined = joined_through_faces(body);
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (joined[q]) continue;
    ++c.apart;
    if (body.particles.flags[q] & Lattice<B>::frozen_flag) ++c.frozen_apart;
    if (body.particles.flags[q] & Lattice<B>::loaded_flag) ++c.loaded_apart;
  }
  c.connected = c.apart == 0;
  if (!c.connected)
    c.why = std::to_string(c.apart) + " particles (" + std::to_string(c.frozen_apart) + " frozen, " +
            std::to_string(c.loaded_apart) + " loaded) share no chain of faces with a support";
  return c;
}

template <class B>
std::vector<bool> in_a_triangle(const B& body) {
  const std::size_t n = body.size();
  const auto& stencil = body.stencil();
  std::vector<bool> in(n, false);
  for (std::size_t p = 0; p < n; ++p)
    for (int a = 0; a < body.bonds.slots && !in[p]; ++a) {
      if (!body.bonds.has(a, p)) continue;
      const std::size_t q = std::size_t(body.bonds.at(a, p));
      for (int b = a + 1; b < body.bonds.slots && !in[p]; ++b) {
        if (!body.bonds.has(b, p)) continue;
        // The offset from q to the third particle r decides whether q and r bond.
        const int di = stencil.offset(b).di - stencil.offset(a).di;
        const int dj = stencil.offset(b).dj - stencil.offset(a).dj;
        const int dk = stencil.offset(b).dk - stencil.offset(a).dk;
        const int slot = stencil.slot_of(di, dj, dk);
        if (slot >= 0 && body.bonds.has(slot, q)) in[p] = true;
      }
    }
  return in;
}

template <class Real>
std::vector<bool> rigidly_attached(const Body<Real, 2>& body) {
  const std::size_t n = body.size();
  const auto& stencil = body.stencil();
  const auto& p = body.particles;
  const int slots = body.bonds.slots;
  const auto supported = [&](std::size_t q) {
    return (p.flags[q] & (fixed_x | fixed_y | fixed_rotation)) != 0;
  };
  // A bond's number: its slot at its end of the lower index, times n, plus that index.
  const auto bond = [&](std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    return std::uint32_t(std::size_t(stencil.slot_of(p.i[b] - p.i[a], p.j[b] - p.j[a])) * n + a);
  };
  // Bonds joined by the triangles they share, as the components of a union-find: each triangle
  // unites its three bonds. Roots are linked from the larger number to the smaller by
  // compare-and-swap, so that triangles can be united on every thread at once; the components
  // are the same sets in any order, so the result does not depend on the number of threads (a
  // breadth-first search over triangles took one parallel loop per frontier, hundreds a design).
  const std::size_t bonds = std::size_t(slots) * n;
  if (bonds > std::size_t(UINT32_MAX))
    throw std::length_error("rigidly_attached: more bonds than 32-bit numbers");
  std::vector<std::uint32_t> parent(bonds);
  for_each_chunk(bonds, [&](std::size_t begin, std::size_t end) {
    for (std::size_t e = begin; e < end; ++e) parent[e] = std::uint32_t(e);
  });
  const auto find = [&](std::uint32_t x) {
    for (;;) {
      const std::uint32_t up = std::atomic_ref<std::uint32_t>(parent[x]).load(std::memory_order_relaxed);
      if (up == x) return x;
      x = up;
    }
  };
  const auto unite = [&](std::uint32_t x, std::uint32_t y) {
    for (;;) {
      x = find(x), y = find(y);
      if (x == y) return;
      if (x < y) std::swap(x, y);
      std::uint32_t expected = x;
      if (std::atomic_ref<std::uint32_t>(parent[x]).compare_exchange_weak(expected, y,
                                                                          std::memory_order_relaxed))
        return;
    }
  };
  // in_triangle[e]: bond e is a side of a triangle; supported_triangle[e]: e is the first side of
  // a triangle with a supported vertex.
  std::vector<char> in_triangle(bonds, 0), supported_triangle(bonds, 0);
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a)
      for (int k = 0; k < slots; ++k) {
        if (!body.bonds.has(k, a)) continue;
        const std::size_t b = std::size_t(body.bonds.at(k, a));
        if (b < a) continue;
        for (int l = k + 1; l < slots; ++l) {
          if (!body.bonds.has(l, a)) continue;
          const std::size_t w = std::size_t(body.bonds.at(l, a));
          if (w < a) continue;
          // Each triangle once, at its vertex of the lowest index.
          const int s = stencil.slot_of(p.i[w] - p.i[b], p.j[w] - p.j[b]);
          if (s < 0 || !body.bonds.has(s, b)) continue;
          const std::uint32_t ab = bond(a, b), aw = bond(a, w), bw = bond(b, w);
          for (const std::uint32_t e : {ab, aw, bw})
            std::atomic_ref<char>(in_triangle[e]).store(1, std::memory_order_relaxed);
          if (supported(a) || supported(b) || supported(w))
            std::atomic_ref<char>(supported_triangle[ab]).store(1, std::memory_order_relaxed);
          unite(ab, aw);
          unite(ab, bw);
        }
      }
  });
  // A component is attached if one of its triangles has a supported vertex.
  std::vector<char> attached_root(bonds, 0);
  for_each_chunk(bonds, [&](std::size_t begin, std::size_t end) {
    for (std::size_t e = begin; e < end; ++e)
      if (supported_triangle[e])
        std::atomic_ref<char>(attached_root[find(std::uint32_t(e))]).store(1, std::memory_order_relaxed);
  });
  std::vector<char> attached(n, 0);
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      attached[a] = supported(a);
      for (int k = 0; k < slots && !attached[a]; ++k) {
        if (!body.bonds.has(k, a)) continue;
        const std::uint32_t e = bond(a, std::size_t(body.bonds.at(k, a)));
        attached[a] = in_triangle[e] && attached_root[find(e)];
      }
    }
  });
  return std::vector<bool>(attached.begin(), attached.end());
}

namespace {

// The particles of blocks of 2 x 2 x 2 (all 28 pairs bonded: rigid) joined through shared squares
// (blocks one cell apart along an axis; further apart they share a line or a point, a hinge) to a
// block with a supported particle, and the supported particles: a rigid body anchored where it
// holds a support (a clamped particle's rotation holds its bonds' directions, as in 2D a triangle
// with a supported vertex).
template <class Real>
std::vector<char> attached_blocks(const Body<Real, 3>& body) {
  const std::size_t n = body.size();
  const auto& p = body.particles;
  // The blocks of 2 x 2 x 2 particles, each numbered by its particle of the lowest cell; -1 where
  // a cell of the block is empty.
  std::vector<char> block(n, 0);
  const auto at = [&](std::size_t q, int di, int dj, int dk) {
    return body.index.find(p.i[q] + di, p.j[q] + dj, p.k[q] + dk);
  };
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      bool full = true;
      for (int c = 1; c < 8 && full; ++c) full = at(q, c & 1, (c >> 1) & 1, (c >> 2) & 1) >= 0;
      block[q] = full;
    }
  });
  // Blocks one cell apart along an axis share a square of four particles: a rigid joint. Their
  // components by union-find, in the particles' order (the same sets whatever the threads).
  std::vector<std::size_t> parent(n);
  for (std::size_t q = 0; q < n; ++q) parent[q] = q;
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t q = 0; q < n; ++q) {
    if (!block[q]) continue;
    for (int axis = 0; axis < 3; ++axis) {
      const std::int32_t r = at(q, axis == 0, axis == 1, axis == 2);
      if (r < 0 || !block[std::size_t(r)]) continue;
      const std::size_t x = find(q), y = find(std::size_t(r));
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    }
  }
  // A component is attached if one of its blocks holds a supported particle.
  std::vector<char> attached_root(n, 0);
  const auto corner = [&](std::size_t q, int c) {
    return std::size_t(at(q, c & 1, (c >> 1) & 1, (c >> 2) & 1));
  };
  for (std::size_t q = 0; q < n; ++q) {
    if (!block[q]) continue;
    for (int c = 0; c < 8; ++c)
      if (is_supported(body, corner(q, c))) attached_root[find(q)] = 1;
  }
  std::vector<char> attached(n, 0);
  for (std::size_t q = 0; q < n; ++q) {
    if (is_supported(body, q)) attached[q] = 1;
    if (!block[q] || !attached_root[find(q)]) continue;
    for (int c = 0; c < 8; ++c) attached[corner(q, c)] = 1;
  }
  return attached;
}

}  // namespace

template <class Real>
std::vector<bool> rigidly_attached(const Body<Real, 3>& body) {
  const std::size_t n = body.size();
  const auto& stencil = body.stencil();
  const int slots = body.bonds.slots;
  // The anchored blocks, then grown: a particle joins once it is bonded to attached particles in
  // three directions that span space (its offsets to them not coplanar). Each particle keeps a
  // basis of the directions it has met so far: one vector, two not parallel, three not coplanar.
  std::vector<char> attached = attached_blocks(body);
  std::vector<std::array<std::array<int, 3>, 2>> basis(n);
  std::vector<unsigned char> rank(n, 0);
  std::vector<std::size_t> queue;
  for (std::size_t q = 0; q < n; ++q)
    if (attached[q]) queue.push_back(q);
  const auto cross = [](const std::array<int, 3>& a, const std::array<int, 3>& b) {
    return std::array<int, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                              a[0] * b[1] - a[1] * b[0]};
  };
  // Processed in the order they joined (first the anchored blocks in index order): the set reached
  // is the same whatever the order, as joining only ever adds directions.
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t a = queue[head];
    for (int k = 0; k < slots; ++k) {
      if (!body.bonds.has(k, a)) continue;
      const std::size_t q = std::size_t(body.bonds.at(k, a));
      if (attached[q]) continue;
      // The direction from q to its newly attached neighbour a: minus slot k's offset from a.
      const LatticeOffset o = stencil.offset(k);
      const std::array<int, 3> d{-o.di, -o.dj, -o.dk};
      auto& b = basis[q];
      if (rank[q] == 0) {
        b[0] = d, rank[q] = 1;
      } else if (rank[q] == 1) {
        const auto c = cross(b[0], d);
        if (c[0] != 0 || c[1] != 0 || c[2] != 0) b[1] = d, rank[q] = 2;
      } else {
        const auto c = cross(b[0], b[1]);
        if (c[0] * d[0] + c[1] * d[1] + c[2] * d[2] != 0) rank[q] = 3, attached[q] = 1, queue.push_back(q);
      }
    }
  }
  return std::vector<bool>(attached.begin(), attached.end());
}

template std::vector<bool> rigidly_attached(const Body<float, 3>&);
template std::vector<bool> rigidly_attached(const Body<double, 3>&);
template std::vector<bool> connected_to_supports(const Body<float, 3>&);
template std::vector<bool> connected_to_supports(const Body<double, 3>&);
template std::vector<bool> joined_through_faces(const Body<float, 3>&);
template std::vector<bool> joined_through_faces(const Body<double, 3>&);
template DesignConnectivity design_connectivity(const Body<float, 3>&);
template DesignConnectivity design_connectivity(const Body<double, 3>&);
template std::vector<bool> in_a_triangle(const Body<float, 3>&);
template std::vector<bool> in_a_triangle(const Body<double, 3>&);
template std::vector<bool> rigidly_attached(const Body<float, 2>&);
template std::vector<bool> rigidly_attached(const Body<double, 2>&);
template std::vector<bool> connected_to_supports(const Body<float, 2>&);
template std::vector<bool> connected_to_supports(const Body<double, 2>&);
template std::vector<bool> joined_through_faces(const Body<float, 2>&);
template std::vector<bool> joined_through_faces(const Body<double, 2>&);
template DesignConnectivity design_connectivity(const Body<float, 2>&);
template DesignConnectivity design_connectivity(const Body<double, 2>&);
template std::vector<bool> in_a_triangle(const Body<float, 2>&);
template std::vector<bool> in_a_triangle(const Body<double, 2>&);

}  // namespace mpstopo
