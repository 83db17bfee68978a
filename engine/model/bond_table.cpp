#include "engine/model/bond_table.h"

#include "engine/model/force_evaluator.h"
#include "engine/model/simd_dispatch.h"

namespace mpstopo {

template <class Real>
void BondTable<Real>::build(const LatticeStencil& stencil, const Particles<Real>& particles,
                            const LatticeIndex& index) {
  stride = particles.size();
  slots = stencil.size();
  neighbour.assign(std::size_t(slots) * stride, 0);
  pair_factor.assign(std::size_t(slots) * stride, 0.0f);
  for (int k = 0; k < slots; ++k) {
    const LatticeOffset o = stencil.offset(k);
    for_each_chunk(stride, [&](std::size_t begin, std::size_t end) {
      for (std::size_t p = begin; p < end; ++p) {
        const std::int32_t q = index.find(particles.i[p] + o.di, particles.j[p] + o.dj);
        const std::size_t at = std::size_t(k) * stride + p;
        neighbour[at] = q >= 0 ? q : std::int32_t(p);
        pair_factor[at] = q >= 0 ? 1.0f : 0.0f;
      }
    });
  }
  find_runs();
}

template <class Real>
void BondTable<Real>::find_runs() {
  const std::size_t w = simd_kernels<Real>().lanes;
  run_lanes = w;
  runs.clear();
  unit.clear();
  run_start.clear();
  if (slots > 32) return;  // wider stencils: the kernels test each batch
  runs.assign(stride / w, 0u);
  unit.assign(stride / w, 0u);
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
        if (run) runs[b] |= 1u << k;
        if (run && ones) unit[b] |= 1u << k;
        run_start[b * std::size_t(slots) + std::size_t(k)] = neighbour[at];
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
