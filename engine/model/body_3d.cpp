#include "engine/model/body_3d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace mpstopo {

template <class Real>
Body3<Real>::Body3(const Material& material, double spacing, double influence_radius,
                   SurfaceCorrection correction)
    : material_(material),
      stencil_(influence_radius, 3),
      spacing_(spacing),
      correction_(correction),
      mass_(material.density * spacing * spacing * spacing),
      spin_inertia_(mass_ * spacing * spacing / 6),
      slots_(make_slot_constants<Real>(stencil_, material, spacing)) {}

template <class Real>
void Body3<Real>::fill(const Box3& box, const std::function<bool(double, double, double)>& inside) {
  const double l0 = spacing_, tolerance = 1e-9 * l0;
  const auto first_cell = [&](double lo) { return std::ceil((lo - tolerance) / l0 - 0.5); };
  const auto last_cell = [&](double hi) { return std::floor((hi + tolerance) / l0 - 0.5); };
  const std::array<double, 3> lo{first_cell(box.xmin), first_cell(box.ymin), first_cell(box.zmin)};
  const std::array<double, 3> hi{last_cell(box.xmax), last_cell(box.ymax), last_cell(box.zmax)};
  for (int d = 0; d < 3; ++d)
    if (!(std::abs(lo[std::size_t(d)]) < 1e9 && std::abs(hi[std::size_t(d)]) < 1e9))
      throw std::length_error("Body3::fill: a cell index does not fit a 32-bit integer");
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
  Particles3<Real> old = std::move(particles);
  particles = Particles3<Real>{};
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

template <class Real>
void Body3<Real>::rebuild_bonds() {
  index.build(particles.i.data(), particles.j.data(), particles.k.data(), size(), stencil_.reach());
  bonds.build(stencil_, particles, index);
  update_surface_correction();
}

template <class Real>
void Body3<Real>::update_surface_correction() {
  apply_surface_correction(correction_, stencil_, particles, bonds);
  bonds.find_runs();
}

template <class Real>
kernels::StateView3<Real> Body3<Real>::state_view() const {
  const auto& p = particles;
  return {p.ux.data(), p.uy.data(), p.uz.data(), p.tx.data(), p.ty.data(),
          p.tz.data(), p.qw.data(), p.qx.data(), p.qy.data(), p.qz.data()};
}

template class Body3<float>;
template class Body3<double>;

}  // namespace mpstopo
