// A body: the particles of a lattice, their fixed bond list, and the constants every kernel
// needs. It is what a solver works on and what the optimiser compacts and grows.
#pragma once

#include <vector>

#include "engine/model/bond_table.h"
#include "engine/model/box.h"
#include "engine/model/lattice_index.h"
#include "engine/model/lattice_stencil.h"
#include "engine/model/material.h"
#include "engine/model/particles.h"
#include "engine/model/region.h"
#include "engine/model/surface_correction.h"
#include "kernels/bond_model.h"
#include "kernels/kernel_views.h"

namespace mpstopo {

using kernels::Kinematics;

// The per-slot constants of (5)-(14) for a material, spacing and stencil.
template <class Real>
std::vector<kernels::SlotConstants<Real>> make_slot_constants(const LatticeStencil& stencil,
                                                              const Material& material, double spacing);

template <class Real>
class Body {
 public:
  Body(const Material& material, double spacing, double influence_radius, SurfaceCorrection correction);

  // Adds a particle at every empty cell whose centre lies in the region (engine/model/region.h;
  // body.fill({{xmin, ymin, xmax, ymax}, ...}) for a union of boxes), in row-major (j, then i)
  // order. Bonds are not built: call rebuild_bonds() once the cells are placed.
  void fill(const Region& region);
  // Rebuilds the lattice index, the bond table and the surface correction from the cells.
  void rebuild_bonds();
  // Recomputes the surface correction of the current bonds.
  void update_surface_correction();

  std::size_t size() const { return particles.size(); }
  double x0(std::size_t p) const { return (particles.i[p] + 0.5) * spacing_; }
  double y0(std::size_t p) const { return (particles.j[p] + 0.5) * spacing_; }

  const Material& material() const { return material_; }
  const LatticeStencil& stencil() const { return stencil_; }
  double spacing() const { return spacing_; }
  SurfaceCorrection correction() const { return correction_; }
  double mass() const { return mass_; }                  // m = rho l0^2 t
  double spin_inertia() const { return spin_inertia_; }  // I = m l0^2 / 6, (14)
  const std::vector<kernels::SlotConstants<Real>>& slots() const { return slots_; }

  kernels::StateView<Real> state_view() const;
  kernels::BondView<Real> bond_view() const { return bonds.view(slots_.data()); }

  Particles<Real> particles;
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

extern template class Body<float>;
extern template class Body<double>;

}  // namespace mpstopo
