#include "engine/optimize/design_domain.h"

#include <algorithm>

#include "engine/model/lattice_body.h"

namespace mpstopo {

template <class B, class Frozen>
void DesignDomain::assign(const B& full, const Frozen& frozen) {
  using L = Lattice<B>;
  dimension_ = L::dimension;
  if (full.size() == 0) return;
  LatticeCell lo, hi;
  cell_bounds(full, lo, hi);
  imin_ = lo.i, jmin_ = lo.j, kmin_ = lo.k;
  width_ = (long long)hi.i - lo.i + 1;
  height_ = (long long)hi.j - lo.j + 1;
  depth_ = (long long)hi.k - lo.k + 1;
  roles_.assign(std::size_t(width_ * height_ * depth_), CellRole::outside);
  for (std::size_t q = 0; q < full.size(); ++q) {
    const std::uint8_t flags = full.particles.flags[q];
    CellRole role = CellRole::design;
    if (flags & L::support_flags)
      role = CellRole::support;
    else if (flags & L::loaded_flag)
      role = CellRole::fixed_material;
    if (role == CellRole::design && frozen(q)) role = CellRole::fixed_material;
    const LatticeCell c = cell_of(full, q);
    roles_[std::size_t((((long long)c.k - kmin_) * height_ + (c.j - jmin_)) * width_ + (c.i - imin_))] = role;
    if (role != CellRole::support) ++structural_;
  }
}

template <class Real>
DesignDomain::DesignDomain(const Body<Real, 2>& full, const Region& frozen) {
  const double tol = 1e-9 * full.spacing();
  const auto& p = full.particles;
  assign(full,
         [&](std::size_t q) { return frozen.contains_cell(p.i[q], p.j[q], full.x0(q), full.y0(q), tol); });
}

template <class Real>
DesignDomain::DesignDomain(const Body<Real, 3>& full, const std::vector<Box<3>>& frozen) {
  const double tol = 1e-9 * full.spacing();
  assign(full, [&](std::size_t q) {
    return std::any_of(frozen.begin(), frozen.end(),
                       [&](const Box<3>& b) { return b.contains(full.x0(q), full.y0(q), full.z0(q), tol); });
  });
}

template <class B>
void DesignDomain::mark_frozen(B& body) const {
  for (std::size_t q = 0; q < body.size(); ++q)
    if (role(cell_of(body, q)) == CellRole::fixed_material)
      body.particles.flags[q] |= Lattice<B>::frozen_flag;
}

template void DesignDomain::mark_frozen(Body<float, 2>&) const;
template void DesignDomain::mark_frozen(Body<double, 2>&) const;
template void DesignDomain::mark_frozen(Body<float, 3>&) const;
template void DesignDomain::mark_frozen(Body<double, 3>&) const;
template DesignDomain::DesignDomain(const Body<float, 2>&, const Region&);
template DesignDomain::DesignDomain(const Body<double, 2>&, const Region&);
template DesignDomain::DesignDomain(const Body<float, 3>&, const std::vector<Box<3>>&);
template DesignDomain::DesignDomain(const Body<double, 3>&, const std::vector<Box<3>>&);

}  // namespace mpstopo
