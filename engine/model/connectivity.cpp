#include "engine/model/connectivity.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdint>

#include "engine/model/force_evaluator.h"

namespace mpstopo {

template <class Real>
std::vector<bool> connected_to_supports(const Body<Real>& body) {
  const std::size_t n = body.size();
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> stack;
  for (std::size_t p = 0; p < n; ++p)
    if (body.particles.flags[p] & (fixed_x | fixed_y | fixed_rotation)) reached[p] = true, stack.push_back(p);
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

template <class Real>
std::vector<bool> joined_through_faces(const Body<Real>& body) {
  const std::size_t n = body.size();
  const auto& p = body.particles;
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> stack;
  for (std::size_t q = 0; q < n; ++q)
    if (p.flags[q] & (fixed_x | fixed_y | fixed_rotation)) reached[q] = true, stack.push_back(q);
  constexpr int faces[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!stack.empty()) {
    const std::size_t q = stack.back();
    stack.pop_back();
    for (const auto& f : faces) {
      const std::int32_t r = body.index.find(p.i[q] + f[0], p.j[q] + f[1]);
      if (r >= 0 && !reached[std::size_t(r)]) reached[std::size_t(r)] = true, stack.push_back(std::size_t(r));
    }
  }
  return reached;
}

template <class Real>
DesignConnectivity design_connectivity(const Body<Real>& body) {
  DesignConnectivity c;
  const auto joined = joined_through_faces(body);
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (joined[q]) continue;
    ++c.apart;
    if (body.particles.flags[q] & frozen) ++c.frozen_apart;
    if (body.particles.flags[q] & loaded) ++c.loaded_apart;
  }
  c.connected = c.apart == 0;
  if (!c.connected)
    c.why = std::to_string(c.apart) + " particles (" + std::to_string(c.frozen_apart) + " frozen, " +
            std::to_string(c.loaded_apart) + " loaded) share no chain of faces with a support";
  return c;
}

template <class Real>
std::vector<bool> in_a_triangle(const Body<Real>& body) {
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
        const int slot = stencil.slot_of(di, dj);
        if (slot >= 0 && body.bonds.has(slot, q)) in[p] = true;
      }
    }
  return in;
}

template <class Real>
std::vector<bool> rigidly_attached(const Body<Real>& body) {
  const std::size_t n = body.size();
  const auto& stencil = body.stencil();
  const auto& p = body.particles;
  const int slots = body.bonds.slots;
  const auto supported = [&](std::size_t q) {
    return (p.flags[q] & (fixed_x | fixed_y | fixed_rotation)) != 0;
  };
  // The slot of the bond from a to b, looked up by lattice offset.
  const auto slot_between = [&](std::size_t a, std::size_t b) {
    return stencil.slot_of(p.i[b] - p.i[a], p.j[b] - p.j[a]);
  };
  // Reached bonds, each marked once, at its end of the lower index. A breadth-first search over
  // triangles, one frontier of bonds at a time, the frontier's bonds in parallel: a bond is
  // reached by whichever triangle marks it first, and what is reached in the end is the same set
  // whatever the order (the closure of the supports' triangles), so the result does not depend
  // on the number of threads.
  std::vector<char> mark(std::size_t(slots) * n, 0);
  const auto at = [&](std::size_t a, std::size_t b) {
    return a < b ? std::size_t(slot_between(a, b)) * n + a : std::size_t(slot_between(b, a)) * n + b;
  };
  using Bond = std::pair<std::uint32_t, std::uint32_t>;
  // Marks bond (a, b) and queues it if it was not reached before.
  const auto reach = [&](std::size_t a, std::size_t b, std::vector<Bond>& queue) {
    if (std::atomic_ref<char>(mark[at(a, b)]).exchange(1, std::memory_order_relaxed) == 0)
      queue.push_back({std::uint32_t(a), std::uint32_t(b)});
  };
  // The third vertices w of the triangles on bond (a, b).
  const auto for_each_apex = [&](std::size_t a, std::size_t b, auto&& f) {
    for (int k = 0; k < slots; ++k) {
      if (!body.bonds.has(k, a)) continue;
      const std::size_t w = std::size_t(body.bonds.at(k, a));
      if (w == b) continue;
      const int s = slot_between(b, w);
      if (s >= 0 && body.bonds.has(s, b)) f(w);
    }
  };
  // Frontiers are made chunk by chunk; tbb's workers each keep their own list.
  const auto expand = [&](std::size_t count, auto&& visit) {
    tbb::enumerable_thread_specific<std::vector<Bond>> found;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 256), [&](const auto& r) {
      std::vector<Bond>& local = found.local();
      for (std::size_t e = r.begin(); e < r.end(); ++e) visit(e, local);
    });
    std::vector<Bond> next;
    for (const std::vector<Bond>& local : found) next.insert(next.end(), local.begin(), local.end());
    return next;
  };
  // The first frontier: the triangles with a supported vertex.
  std::vector<Bond> frontier = expand(n, [&](std::size_t a, std::vector<Bond>& out) {
    if (!supported(a)) return;
    for (int k = 0; k < slots; ++k) {
      if (!body.bonds.has(k, a)) continue;
      const std::size_t b = std::size_t(body.bonds.at(k, a));
      for_each_apex(a, b, [&](std::size_t w) {
        reach(a, b, out);
        reach(a, w, out);
        reach(b, w, out);
      });
    }
  });
  while (!frontier.empty())
    frontier = expand(frontier.size(), [&](std::size_t e, std::vector<Bond>& out) {
      const std::size_t a = frontier[e].first, b = frontier[e].second;
      for_each_apex(a, b, [&](std::size_t w) {
        reach(a, w, out);
        reach(b, w, out);
      });
    });
  std::vector<char> attached(n, 0);
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      attached[a] = supported(a);
      for (int k = 0; k < slots && !attached[a]; ++k)
        if (body.bonds.has(k, a)) attached[a] = mark[at(a, std::size_t(body.bonds.at(k, a)))];
    }
  });
  return std::vector<bool>(attached.begin(), attached.end());
}

template std::vector<bool> rigidly_attached(const Body<float>&);
template std::vector<bool> rigidly_attached(const Body<double>&);
template std::vector<bool> connected_to_supports(const Body<float>&);
template std::vector<bool> connected_to_supports(const Body<double>&);
template std::vector<bool> joined_through_faces(const Body<float>&);
template std::vector<bool> joined_through_faces(const Body<double>&);
template DesignConnectivity design_connectivity(const Body<float>&);
template DesignConnectivity design_connectivity(const Body<double>&);
template std::vector<bool> in_a_triangle(const Body<float>&);
template std::vector<bool> in_a_triangle(const Body<double>&);

}  // namespace mpstopo
