#include "engine/model/body.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "engine/model/lattice_extent.h"
#include "engine/model/surface_correction.h"

namespace mpstopo {

template <class Real>
std::vector<kernels::SlotConstants<Real>> make_slot_constants(const LatticeStencil& stencil,
                                                              const Material& material, double spacing) {
  // d of (7)-(11); in 3D the solid's Lame constant and a particle's volume l0^3, in 2D those of the
  // plane model and l0^2 t.
  const bool solid = stencil.dimension() == 3;
  const double d = stencil.dimension();
  const double n0 = stencil.n0();
  const double mu = material.shear_modulus();
  const double lambda = solid ? material.solid_lame_lambda() : material.lame_lambda();
  const double volume = spacing * spacing * (solid ? spacing : material.thickness);
  std::vector<kernels::SlotConstants<Real>> slots;
  for (int k = 0; k < stencil.size(); ++k) {
    const double len = stencil.distance(k) * spacing;
    const double w = stencil.weight(k);
    kernels::SlotConstants<Real> c;
    c.r0x = Real(stencil.offset(k).di * spacing);
    c.r0y = Real(stencil.offset(k).dj * spacing);
    c.inv_len0 = Real(1 / len);
    c.len0_2 = Real(len * len);
    c.inv_len0_2 = Real(1 / (len * len));
    c.strain_weight = Real(lambda * d / n0 * w);
    c.dev_stiffness = Real(4 * mu * d * volume * w / (n0 * len * len));
    c.hydro_weight = Real(d * volume * w / n0);
    c.bond_stress = Real(2 * mu / len);
    c.vm_weight = Real(d / n0 * w);
    c.r0z = Real(stencil.offset(k).dk * spacing);
    slots.push_back(c);
  }
  return slots;
}

template <class Real, int Dimension>
Body<Real, Dimension>::Body(const Material& material, double spacing, double influence_radius,
                            SurfaceCorrection correction)
    : material_(material),
      stencil_(influence_radius, Dimension),
      spacing_(spacing),
      correction_(correction),
      mass_(material.density * spacing * spacing * (Dimension == 3 ? spacing : material.thickness)),
      spin_inertia_(mass_ * spacing * spacing / 6),
      slots_(make_slot_constants<Real>(stencil_, material, spacing)) {}

template <class Real, int Dimension>
void Body<Real, Dimension>::fill(const Region& region,
                                 const std::optional<CellClip>& clip) requires(Dimension == 2) {
  // The new cells, row-major and without repeats, counted before any column grows: every
  // column is resized once, to its final length.
  const LatticeExtent extent = lattice_extent(region.bounds(spacing_), spacing_);
  if (!extent.indexable())
    throw std::length_error(extent.indices_fit ? "Body::fill: more cells than the lattice index can hold"
                                               : "Body::fill: a cell index does not fit a 32-bit integer");
  const std::vector<CellIndex> cells = region_cells(region, spacing_, clip);
  std::vector<CellIndex> existing;
  for (std::size_t p = 0; p < size(); ++p) existing.push_back({particles.i[p], particles.j[p]});
  std::sort(existing.begin(), existing.end());
  std::vector<CellIndex> fresh;
  std::set_difference(cells.begin(), cells.end(), existing.begin(), existing.end(),
                      std::back_inserter(fresh));
  const std::size_t first = size();
  particles.resize(first + fresh.size());
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    particles.i[first + k] = fresh[k].i;
    particles.j[first + k] = fresh[k].j;
  }
}

template <class Real, int Dimension>
void Body<Real, Dimension>::fill(
    const Box<3>& box, const std::function<bool(double, double, double)>& inside) requires(Dimension == 3) {
  const double l0 = spacing_, tolerance = 1e-9 * l0;
  const auto first_cell = [&](double lo) { return std::ceil((lo - tolerance) / l0 - 0.5); };
  const auto last_cell = [&](double hi) { return std::floor((hi + tolerance) / l0 - 0.5); };
  const std::array<double, 3> lo{first_cell(box.xmin), first_cell(box.ymin), first_cell(box.zmin)};
  const std::array<double, 3> hi{last_cell(box.xmax), last_cell(box.ymax), last_cell(box.zmax)};
  for (int d = 0; d < 3; ++d)
    if (!(std::abs(lo[std::size_t(d)]) < 1e9 && std::abs(hi[std::size_t(d)]) < 1e9))
      throw std::length_error("Body::fill: a cell index does not fit a 32-bit integer");
  using Cell = std::array<std::int32_t, 3>;  // (k, j, i): sorted, the order of the particles
  std::vector<Cell> cells;
  for (auto k = std::int32_t(lo[2]); k <= std::int32_t(hi[2]); ++k)
    for (auto j = std::int32_t(lo[1]); j <= std::int32_t(hi[1]); ++j)
      for (auto i = std::int32_t(lo[0]); i <= std::int32_t(hi[0]); ++i)
        if (!inside || inside((i + 0.5) * l0, (j + 0.5) * l0, (k + 0.5) * l0)) cells.push_back({k, j, i});
  std::vector<Cell> all;
  for (std::size_t p = 0; p < size(); ++p) all.push_back({particles.k[p], particles.j[p], particles.i[p]});
  const std::size_t existing = all.size();
  all.insert(all.end(), cells.begin(), cells.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  if (all.size() == existing) return;
  // Existing particles keep their state; the union is reordered so that rows stay contiguous.
  Particles<Real, 3> old = std::move(particles);
  particles = Particles<Real, 3>{};
  particles.resize(all.size());
  LatticeIndex old_index;
  old_index.build(old.i.data(), old.j.data(), old.k.data(), old.size(), 0);
  std::vector<std::int32_t> from(all.size(), -1);  // the old particle of each cell, -1 for a new one
  for (std::size_t p = 0; p < all.size(); ++p) {
    const auto [k, j, i] = all[p];
    if (old.size()) from[p] = old_index.find(i, j, k);
    particles.i[p] = i, particles.j[p] = j, particles.k[p] = k;
  }
  // Every column of an old particle is copied: both bodies visit their columns in the same order.
  std::vector<const void*> sources;
  old.for_each_column([&](const auto& c) { sources.push_back(&c); });
  std::size_t column = 0;
  particles.for_each_column([&](auto& c) {
    using C = std::remove_reference_t<decltype(c)>;
    const C& source = *static_cast<const C*>(sources[column++]);
    for (std::size_t p = 0; p < all.size(); ++p)
      if (from[p] >= 0) c[p] = source[std::size_t(from[p])];
  });
}

template <class Real, int Dimension>
void Body<Real, Dimension>::rebuild_bonds() {
  if constexpr (Dimension == 3)
    index.build(particles.i.data(), particles.j.data(), particles.k.data(), size(), stencil_.reach());
  else
    index.build(particles.i.data(), particles.j.data(), size(), stencil_.reach());
  bonds.build(stencil_, particles, index);
  update_surface_correction();
}

template <class Real, int Dimension>
void Body<Real, Dimension>::update_surface_correction() {
  apply_surface_correction(correction_, stencil_, particles, bonds);
  bonds.find_runs();
}

template <class Real, int Dimension>
StateViewOf<Real, Dimension> Body<Real, Dimension>::state_view() const {
  const auto& p = particles;
  if constexpr (Dimension == 3)
    return {p.ux.data(), p.uy.data(), p.uz.data(), p.tx.data(), p.ty.data(),
            p.tz.data(), p.qw.data(), p.qx.data(), p.qy.data(), p.qz.data()};
  else
    return {p.ux.data(), p.uy.data(), p.theta.data(), p.half_sin.data(), p.half_vers.data()};
}

template std::vector<kernels::SlotConstants<float>> make_slot_constants(const LatticeStencil&,
                                                                        const Material&, double);
template std::vector<kernels::SlotConstants<double>> make_slot_constants(const LatticeStencil&,
                                                                         const Material&, double);
// Member by member rather than `template class`: clang before 16 instantiates a class's members
// whose requires-clause fails (the other lattice's fill and z0) in an explicit instantiation.
#define MPSTOPO_BODY_MEMBERS(Real, D)                                               \
  template Body<Real, D>::Body(const Material&, double, double, SurfaceCorrection); \
  template void Body<Real, D>::rebuild_bonds();                                     \
  template void Body<Real, D>::update_surface_correction();                         \
  template StateViewOf<Real, D> Body<Real, D>::state_view() const;
MPSTOPO_BODY_MEMBERS(float, 2)
MPSTOPO_BODY_MEMBERS(double, 2)
MPSTOPO_BODY_MEMBERS(float, 3)
MPSTOPO_BODY_MEMBERS(double, 3)
#undef MPSTOPO_BODY_MEMBERS
template void Body<float, 2>::fill(const Region&, const std::optional<CellClip>&);
template void Body<double, 2>::fill(const Region&, const std::optional<CellClip>&);
template void Body<float, 3>::fill(const Box<3>&, const std::function<bool(double, double, double)>&);
template void Body<double, 3>::fill(const Box<3>&, const std::function<bool(double, double, double)>&);

}  // namespace mpstopo
