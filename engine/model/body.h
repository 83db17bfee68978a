// A body: the particles of a lattice, their fixed bond list, and the constants every kernel
// needs. It is what a solver works on and what the optimiser compacts and grows. Dimension 2 is
// the square lattice (a plate of thickness t, three unknowns a particle), 3 the cubic one (the 26
// neighbours within re = 2 l0, six unknowns a particle); both share the stencil, bond table and
// surface correction.
#pragma once

#include <array>
#include <functional>
#include <type_traits>
#include <vector>

#include "engine/model/bond_table.h"
#include "engine/model/box.h"
#include "engine/model/lattice_index.h"
#include "engine/model/lattice_stencil.h"
#include "engine/model/material.h"
#include "engine/model/particles.h"
#include "engine/model/region.h"
#include "kernels/kernel_views.h"

namespace mpstopo {

using kernels::Kinematics;

// The model of the bonds near a free surface a body is made with: the seed model without
// correction, or the directional pair factor of engine/model/surface_correction.h (the default).
enum class SurfaceCorrection { none, directional };

// The per-slot constants of (5)-(14) for a material, spacing and stencil.
template <class Real>
std::vector<kernels::SlotConstants<Real>> make_slot_constants(const LatticeStencil& stencil,
                                                              const Material& material, double spacing);

// The particle state the force passes of a lattice read.
template <class Real, int Dimension>
using StateViewOf = std::conditional_t<Dimension == 2, kernels::StateView<Real>, kernels::StateView3<Real>>;

template <class Real, int Dimension>
class Body {
 public:
  static constexpr int dimension = Dimension;
  using ParticlesType = Particles<Real, Dimension>;

  Body(const Material& material, double spacing, double influence_radius, SurfaceCorrection correction);

  // Adds a particle at every empty cell whose centre lies in the region (engine/model/region.h;
  // body.fill({{xmin, ymin, xmax, ymax}, ...}) for a union of boxes), in row-major (j, then i)
  // order after the particles already there. Bonds are not built: call rebuild_bonds() once the
  // cells are placed. With a clip, only the region's cells inside it (one rank's part of a body).
  void fill(const Region& region,
            const std::optional<CellClip>& clip = std::nullopt) requires(Dimension == 2);
  // Adds a particle at every empty cell whose centre lies in the box and, if given, satisfies
  // inside(x, y, z). All particles are then ordered by k, then j, then i (existing ones keep their
  // state), so that the neighbours of a row are contiguous for the SIMD kernels.
  void fill(const Box<3>& box,
            const std::function<bool(double, double, double)>& inside = {}) requires(Dimension == 3);
  // Rebuilds the lattice index, the bond table and the surface correction from the cells.
  void rebuild_bonds();
  // Recomputes the surface correction of the current bonds.
  void update_surface_correction();

  std::size_t size() const { return particles.size(); }
  double x0(std::size_t p) const { return (particles.i[p] + 0.5) * spacing_; }
  double y0(std::size_t p) const { return (particles.j[p] + 0.5) * spacing_; }
  double z0(std::size_t p) const requires(Dimension == 3) { return (particles.k[p] + 0.5) * spacing_; }
  // The reference centre of particle p.
  std::array<double, Dimension> reference(std::size_t p) const {
    if constexpr (Dimension == 3)
      return {x0(p), y0(p), z0(p)};
    else
      return {x0(p), y0(p)};
  }

  const Material& material() const { return material_; }
  const LatticeStencil& stencil() const { return stencil_; }
  double spacing() const { return spacing_; }
  SurfaceCorrection correction() const { return correction_; }
  double mass() const { return mass_; }                  // m = rho l0^2 t, or rho l0^3 in 3D
  double spin_inertia() const { return spin_inertia_; }  // I = m l0^2 / 6 (about any axis in 3D), (14)
  const std::vector<kernels::SlotConstants<Real>>& slots() const { return slots_; }

  StateViewOf<Real, Dimension> state_view() const;
  kernels::BondView<Real> bond_view() const { return bonds.view(slots_.data()); }

  ParticlesType particles;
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

// The members defined in body.cpp are instantiated there, member by member, for float and double
// on both lattices; no `extern template class` here, which would let clang leave the inline ones
// (x0, y0, z0) to that file too.

}  // namespace mpstopo
