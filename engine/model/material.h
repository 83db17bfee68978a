// Isotropic linear elastic material in 2D (docs/MODEL.md (4)).
#pragma once

#include "engine/model/settings_schema.h"

namespace mpstopo {

enum class PlaneModel { strain, stress };

struct Material {
  double young_modulus = 0;  // E, Pa
  double poisson_ratio = 0;  // nu
  double density = 0;        // rho, kg/m^3
  double thickness = 1;      // t, m, out of plane
  PlaneModel plane = PlaneModel::strain;

  // mu = E / (2 (1 + nu)), the same in plane strain and plane stress.
  double shear_modulus() const;
  // lambda = E nu / ((1 + nu)(1 - 2 nu)) in plane strain; lambda* = 2 lambda mu / (lambda + 2 mu)
  // in plane stress.
  double lame_lambda() const;
  // lambda = E nu / ((1 + nu)(1 - 2 nu)) of a solid (the cubic lattice; the plane strain value).
  double solid_lame_lambda() const;
  // P-wave modulus lambda + 2 mu of the chosen plane model: sets the sound speed.
  double p_wave_modulus() const { return lame_lambda() + 2 * shear_modulus(); }
  // The modulus of a beam in bending: E / (1 - nu^2) in plane strain, E in plane stress.
  double bending_modulus() const;
};

// The [material] keys (engine/model/settings_schema.h). Young's modulus, Poisson's ratio and the
// density have no default.
const SettingsSchema<Material>& material_schema();

// Throws InputError naming the key whose value is out of range.
inline void validate(const Material& m) { material_schema().validate(m); }

}  // namespace mpstopo
