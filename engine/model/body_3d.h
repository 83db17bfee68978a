// A body on the cubic lattice: the particles, their fixed bond list (the 26 neighbours within
// re = 2 l0) and the constants every kernel needs. The 3D counterpart of engine/model/body.h, on the
// same stencil, bond table and surface correction.
#pragma once

#include <functional>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/box_3d.h"
#include "engine/model/particles_3d.h"

namespace mpstopo {

template <class Real>
class Body3 {
 public:
  Body3(const Material& material, double spacing, double influence_radius, SurfaceCorrection correction);

  // Adds a particle at every empty cell whose centre lies in the box and, if given, satisfies
  // inside(x, y, z). Particles are ordered by k, then j, then i, so that the neighbours of a row
  // are contiguous for the SIMD kernels. Call rebuild_bonds() once the cells are placed.
  void fill(const Box3& box, const std::function<bool(double, double, double)>& inside = {});
  // Rebuilds the lattice index, the bond table and the surface correction from the cells.
  void rebuild_bonds();
  // Recomputes the surface correction of the current bonds.
  void update_surface_correction();

  std::size_t size() const { return particles.size(); }
  double x0(std::size_t p) const { return (particles.i[p] + 0.5) * spacing_; }
  double y0(std::size_t p) const { return (particles.j[p] + 0.5) * spacing_; }
  double z0(std::size_t p) const { return (particles.k[p] + 0.5) * spacing_; }

  const Material& material() const { return material_; }
  const LatticeStencil& stencil() const { return stencil_; }
  double spacing() const { return spacing_; }
  SurfaceCorrection correction() const { return correction_; }
  double mass() const { return mass_; }                  // m = rho l0^3
  double spin_inertia() const { return spin_inertia_; }  // I = m l0^2 / 6 about any axis, (14)
  const std::vector<kernels::SlotConstants<Real>>& slots() const { return slots_; }

  kernels::StateView3<Real> state_view() const;
  kernels::BondView<Real> bond_view() const { return bonds.view(slots_.data()); }

  Particles3<Real> particles;
  BondTable<Real> bonds;
  LatticeIndex index;

 private:
  Material material_;
  LatticeStencil stencil_;
  double spacing_;
  SurfaceCorrection correction_;
  double mass_, spin_inertia_;
  std::vector<kernels::SlotConstants<Real>> slots_;
};

extern template class Body3<float>;
extern template class Body3<double>;

}  // namespace mpstopo
