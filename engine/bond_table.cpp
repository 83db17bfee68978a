#include "engine/bond_table.h"

namespace mpstopo {

template <class Real>
void BondTable<Real>::build(const LatticeStencil& stencil, const Particles<Real>& particles,
                            const LatticeIndex& index) {
  stride = particles.size();
  slots = stencil.size();
  neighbour.assign(std::size_t(slots) * stride, 0);
  pair_factor.assign(std::size_t(slots) * stride, Real(0));
  for (int k = 0; k < slots; ++k) {
    const LatticeOffset o = stencil.offset(k);
    for (std::size_t p = 0; p < stride; ++p) {
      const std::int32_t q = index.find(particles.i[p] + o.di, particles.j[p] + o.dj);
      const std::size_t at = std::size_t(k) * stride + p;
      neighbour[at] = q >= 0 ? q : std::int32_t(p);
      pair_factor[at] = q >= 0 ? Real(1) : Real(0);
    }
  }
}

template <class Real>
std::size_t BondTable<Real>::count() const {
  std::size_t directed = 0;
  for (const Real g : pair_factor) directed += g != 0;
  return directed / 2;
}

template struct BondTable<float>;
template struct BondTable<double>;

}  // namespace mpstopo
