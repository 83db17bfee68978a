#include "engine/model/bond_table.h"

#include "engine/model/force_evaluator.h"
#include "engine/model/simd_dispatch.h"

namespace mpstopo {

namespace {

// Slot k of particle p bonds to find(k, p) (-1: no particle there).
template <class Real, class Find>
void fill_neighbours(BondTable<Real>& table, int slots, std::size_t n, const Find& find) {
  table.stride = n;
  table.slots = slots;
  table.neighbour.assign(std::size_t(slots) * n, 0);
  table.pair_factor.assign(std::size_t(slots) * n, 0.0f);
  for (int k = 0; k < slots; ++k)
    for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
      for (std::size_t p = begin; p < end; ++p) {
        const std::int32_t q = find(k, p);
        const std::size_t at = std::size_t(k) * n + p;
        table.neighbour[at] = q >= 0 ? q : std::int32_t(p);
        table.pair_factor[at] = q >= 0 ? 1.0f : 0.0f;
      }
    });
  table.find_runs();
}

}  // namespace

template <class Real>
void BondTable<Real>::build(const LatticeStencil& stencil, const Particles<Real, 2>& particles,
                            const LatticeIndex& index) {
  fill_neighbours(*this, stencil.size(), particles.size(), [&](int k, std::size_t p) {
    const LatticeOffset o = stencil.offset(k);
    return index.find(particles.i[p] + o.di, particles.j[p] + o.dj);
  });
}

template <class Real>
void BondTable<Real>::build(const LatticeStencil& stencil, const Particles<Real, 3>& particles,
                            const LatticeIndex& index) {
  fill_neighbours(*this, stencil.size(), particles.size(), [&](int k, std::size_t p) {
    const LatticeOffset o = stencil.offset(k);
    return index.find(particles.i[p] + o.di, particles.j[p] + o.dj, particles.k[p] + o.dk);
  });
}

template <class Real>
void BondTable<Real>::find_runs() {
  const std::size_t w = simd_kernels<Real>().lanes;
  run_lanes = w;
  runs.clear();
  unit.clear();
  partial.clear();
  run_start.clear();
  if (slots > 32) return;  // wider stencils: the kernels test each batch
  runs.assign(stride / w, 0u);
  unit.assign(stride / w, 0u);
  partial.assign(stride / w, 0u);
  run_start.assign(runs.size() * std::size_t(slots), 0);
  for_each_chunk(runs.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b)
      for (int k = 0; k < slots; ++k) {
        const std::size_t at = std::size_t(k) * stride + b * w;
        bool run = true, ones = true;
        for (std::size_t l = 0; l < w && run; ++l) {
          run = neighbour[at + l] == neighbour[at] + std::int32_t(l) && pair_factor[at + l] != 0.0f;
          ones = ones && pair_factor[at + l] == 1.0f;
        }
        std::int32_t start = neighbour[at];
        if (!run) {
          // Missing bonds among the lanes: a partial run when the present ones lie on one run
          // (inside the particles); with none present, the batch's own particles.
          start = std::int32_t(b * w);
          bool first = true, on_run = true;
          for (std::size_t l = 0; l < w && on_run; ++l) {
            if (pair_factor[at + l] == 0.0f) continue;
            if (first) start = neighbour[at + l] - std::int32_t(l), first = false;
            on_run = neighbour[at + l] == start + std::int32_t(l);
          }
          if (on_run && start >= 0 && std::size_t(start) + w <= stride)
            partial[b] |= 1u << k;
          else
            start = neighbour[at];
        }
        if (run) runs[b] |= 1u << k;
        if (run && ones) unit[b] |= 1u << k;
        run_start[b * std::size_t(slots) + std::size_t(k)] = start;
      }
  });
}

template <class Real>
std::size_t BondTable<Real>::count() const {
  std::size_t directed = 0;
  for (const float g : pair_factor) directed += g != 0;
  return directed / 2;
}

template struct BondTable<float>;
template struct BondTable<double>;

}  // namespace mpstopo
