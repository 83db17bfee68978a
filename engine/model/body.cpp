#include "engine/model/body.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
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

template <class Real>
Body<Real>::Body(const Material& material, double spacing, double influence_radius,
                 SurfaceCorrection correction)
    : material_(material),
      stencil_(influence_radius),
      spacing_(spacing),
      correction_(correction),
      mass_(material.density * spacing * spacing * material.thickness),
      spin_inertia_(mass_ * spacing * spacing / 6),
      slots_(make_slot_constants<Real>(stencil_, material, spacing)) {}

template <class Real>
void Body<Real>::fill(const Region& region) {
  // The new cells, row-major and without repeats, counted before any column grows: every
  // column is resized once, to its final length.
  const LatticeExtent extent = lattice_extent(region.bounds(spacing_), spacing_);
  if (!extent.indexable())
    throw std::length_error(extent.indices_fit ? "Body::fill: more cells than the lattice index can hold"
                                               : "Body::fill: a cell index does not fit a 32-bit integer");
  const std::vector<CellIndex> cells = region_cells(region, spacing_);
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

template <class Real>
void Body<Real>::rebuild_bonds() {
  index.build(particles.i.data(), particles.j.data(), size(), stencil_.reach());
  bonds.build(stencil_, particles, index);
  update_surface_correction();
}

template <class Real>
void Body<Real>::update_surface_correction() {
  apply_surface_correction(correction_, stencil_, particles, bonds);
  bonds.find_runs();
}

template <class Real>
kernels::StateView<Real> Body<Real>::state_view() const {
  const auto& p = particles;
  return {p.ux.data(), p.uy.data(), p.theta.data(), p.half_sin.data(), p.half_vers.data()};
}

template std::vector<kernels::SlotConstants<float>> make_slot_constants(const LatticeStencil&,
                                                                        const Material&, double);
template std::vector<kernels::SlotConstants<double>> make_slot_constants(const LatticeStencil&,
                                                                         const Material&, double);
template class Body<float>;
template class Body<double>;

}  // namespace mpstopo
