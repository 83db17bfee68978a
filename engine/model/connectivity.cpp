#include "engine/model/connectivity.h"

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
  const int slots = body.bonds.slots;
  // bond_from[p][slot] -> the slot of the bond p -> q, looked up by lattice offset.
  const auto slot_between = [&](std::size_t p, std::size_t q) {
    return stencil.slot_of(body.particles.i[q] - body.particles.i[p],
                           body.particles.j[q] - body.particles.j[p]);
  };
  std::vector<char> edge(std::size_t(slots) * n, 0);  // reached bonds, marked at both ends
  std::vector<std::pair<std::size_t, std::size_t>> queue;
  const auto reach = [&](std::size_t p, std::size_t q) {
    const int a = slot_between(p, q), b = slot_between(q, p);
    char& mark = edge[std::size_t(a) * n + p];
    if (mark) return;
    mark = 1;
    edge[std::size_t(b) * n + q] = 1;
    queue.push_back({p, q});
  };
  // The third vertices w of the triangles on bond (p, q).
  const auto for_each_apex = [&](std::size_t p, std::size_t q, auto&& f) {
    for (int k = 0; k < slots; ++k) {
      if (!body.bonds.has(k, p)) continue;
      const std::size_t w = std::size_t(body.bonds.at(k, p));
      if (w == q) continue;
      const int s = slot_between(q, w);
      if (s >= 0 && body.bonds.has(s, q)) f(w);
    }
  };
  for (std::size_t s = 0; s < n; ++s) {
    if (!(body.particles.flags[s] & (fixed_x | fixed_y | fixed_rotation))) continue;
    for (int k = 0; k < slots; ++k) {
      if (!body.bonds.has(k, s)) continue;
      const std::size_t q = std::size_t(body.bonds.at(k, s));
      for_each_apex(s, q, [&](std::size_t w) {
        reach(s, q);
        reach(s, w);
        reach(q, w);
      });
    }
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t p = queue[head].first, q = queue[head].second;  // clang 14 captures no bindings
    for_each_apex(p, q, [&](std::size_t w) {
      reach(p, w);
      reach(q, w);
    });
  }
  std::vector<bool> attached(n, false);
  for (std::size_t p = 0; p < n; ++p) {
    attached[p] = (body.particles.flags[p] & (fixed_x | fixed_y | fixed_rotation)) != 0;
    for (int k = 0; k < slots && !attached[p]; ++k) attached[p] = edge[std::size_t(k) * n + p] != 0;
  }
  return attached;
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
