// The fixed bond list, built from the reference lattice (docs/MODEL.md section 1): slot k of
// particle p bonds to the particle at cell (i_p + di_k, j_p + dj_k), if there is one.
#pragma once

#include <cstdint>

#include "engine/model/lattice_index.h"
#include "engine/model/lattice_stencil.h"
#include "engine/model/particles.h"
#include "kernels/kernel_views.h"

namespace mpstopo {

template <class Real>
struct BondTable {
  std::size_t stride = 0;  // = particle count
  int slots = 0;
  Column<std::int32_t> neighbour;  // [k * stride + p]; p itself where there is no bond
  Column<float> pair_factor;       // g of the surface correction; 0 where there is no bond
  // Per SIMD batch, the slots whose neighbours are a contiguous run, and those that are also
  // all pair factor 1 (kernels::BondView::runs, unit).
  std::vector<std::uint32_t> runs, unit;
  std::vector<std::uint32_t> partial;   // runs with missing bonds (kernels::BondView::partial)
  std::vector<std::int32_t> run_start;  // [batch * slots + k]
  std::size_t run_lanes = 0;            // the lane count of the batches: the dispatched kernels'

  // From scratch, all pair factors 1.
  void build(const LatticeStencil& stencil, const Particles<Real, 2>& particles, const LatticeIndex& index);
  // The same on the cubic lattice (a 3D stencil).
  void build(const LatticeStencil& stencil, const Particles<Real, 3>& particles, const LatticeIndex& index);

  bool has(int k, std::size_t p) const { return pair_factor[std::size_t(k) * stride + p] != 0; }
  std::int32_t at(int k, std::size_t p) const { return neighbour[std::size_t(k) * stride + p]; }

  // Undirected bonds (each stored once per end).
  std::size_t count() const;

  // Recomputes `runs`, `unit` and `partial` for the lane count of the SIMD kernels the engine runs
  // (engine/model/simd_dispatch.h); called whenever the neighbours or pair factors change.
  void find_runs();

  kernels::BondView<Real> view(const kernels::SlotConstants<Real>* slot) const {
    return {stride,
            slots,
            neighbour.data(),
            pair_factor.data(),
            slot,
            runs.empty() ? nullptr : runs.data(),
            unit.empty() ? nullptr : unit.data(),
            run_start.empty() ? nullptr : run_start.data(),
            run_lanes,
            partial.empty() ? nullptr : partial.data()};
  }
};

extern template struct BondTable<float>;
extern template struct BondTable<double>;

}  // namespace mpstopo
