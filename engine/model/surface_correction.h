// Surface correction of the bond stiffness (engine issue: "Accuracy near free surfaces").
//
// Next to a free surface bonds are missing, so the sums of (7) and (10) see less than the
// bulk number density and the surface rows are too soft. For every particle i the directional
// number density along a unit vector e is
//     n_i(e) = e . N_i . e,   N_i = sum_j w_ij e_ij (x) e_ij   (over the bonds i has),
// which is n0 / d in every direction in the bulk (d = 2 or 3). A bond i-j gets the pair factor
//     g_ij = (f_i + f_j) / 2,   f_i = (n0 / d) / n_i(e_ij),
// applied to its normal and shear stiffness. g is symmetric (n_i(e) = n_i(-e)), so action =
// reaction, angular momentum and the symmetry of the linearised stiffness hold; it is a
// constant of the reference configuration, so objectivity holds; it is 1 in the bulk, so the
// patch test stays exact. It is recomputed whenever the bond list changes.
//
// Chosen by measurement (tools/surface_correction_study, README "Surface correction"): of the
// arithmetic, geometric and harmonic means, and (in a variant since removed) a volumetric
// factor n0 / n_i on (7) and (11), the arithmetic mean is closest to an independent
// finite-element solution of the cantilever in plane strain and plane stress at every
// resolution; the volumetric factor over-stiffened by 9 to 11 %.
#pragma once

#include "engine/model/body.h"
#include "engine/model/bond_table.h"
#include "engine/model/lattice_stencil.h"
#include "engine/model/particles.h"

namespace mpstopo {

// SurfaceCorrection, the model a scene chooses, is declared with the body (engine/model/body.h).

// Variants measured while choosing the correction (tools/surface_correction_study). The
// scene selects between SurfaceCorrection::none and the chosen default.
enum class PairMean { arithmetic, harmonic, geometric };
struct CorrectionRecipe {
  bool pair_factor = true;  // g_ij from the directional density
  PairMean mean = PairMean::arithmetic;
};

template <class Real>
void apply_surface_correction(const CorrectionRecipe& recipe, const LatticeStencil& stencil,
                              Particles<Real, 2>& particles, BondTable<Real>& bonds);

template <class Real>
void apply_surface_correction(SurfaceCorrection correction, const LatticeStencil& stencil,
                              Particles<Real, 2>& particles, BondTable<Real>& bonds);
// The same on the cubic lattice: N_i is 3 x 3 and the bulk density n0 / 3.
template <class Real>
void apply_surface_correction(SurfaceCorrection correction, const LatticeStencil& stencil,
                              Particles<Real, 3>& particles, BondTable<Real>& bonds);

}  // namespace mpstopo
