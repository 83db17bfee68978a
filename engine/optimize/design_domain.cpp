#include "engine/optimize/design_domain.h"

#include <algorithm>
#include <limits>

namespace mpstopo {

template <class Real>
DesignDomain::DesignDomain(const Body<Real>& full, const Region& frozen) {
  const auto& p = full.particles;
  if (full.size() == 0) return;
  int imax = std::numeric_limits<int>::min(), jmax = imax;
  imin_ = jmin_ = std::numeric_limits<int>::max();
  for (std::size_t q = 0; q < full.size(); ++q) {
    imin_ = std::min(imin_, p.i[q]);
    jmin_ = std::min(jmin_, p.j[q]);
    imax = std::max(imax, p.i[q]);
    jmax = std::max(jmax, p.j[q]);
  }
  width_ = (long long)imax - imin_ + 1;
  height_ = (long long)jmax - jmin_ + 1;
  roles_.assign(std::size_t(width_ * height_), CellRole::outside);
  const double tol = 1e-9 * full.spacing();
  for (std::size_t q = 0; q < full.size(); ++q) {
    CellRole role = CellRole::design;
    if (p.flags[q] & (fixed_x | fixed_y | fixed_rotation))
      role = CellRole::support;
    else if (p.flags[q] & loaded)
      role = CellRole::fixed_material;
    if (role == CellRole::design && frozen.contains_cell(p.i[q], p.j[q], full.x0(q), full.y0(q), tol))
      role = CellRole::fixed_material;
    roles_[std::size_t((p.j[q] - jmin_) * width_ + (p.i[q] - imin_))] = role;
    if (role != CellRole::support) ++structural_;
  }
}

template <class Real>
void DesignDomain::mark_frozen(Body<Real>& body) const {
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q)
    if (role(p.i[q], p.j[q]) == CellRole::fixed_material) p.flags[q] |= frozen;
}

template void DesignDomain::mark_frozen(Body<float>&) const;
template void DesignDomain::mark_frozen(Body<double>&) const;
template DesignDomain::DesignDomain(const Body<float>&, const Region&);
template DesignDomain::DesignDomain(const Body<double>&, const Region&);

}  // namespace mpstopo
