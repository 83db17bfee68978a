#include "engine/model/material.h"

namespace mpstopo {

double Material::shear_modulus() const { return young_modulus / (2 * (1 + poisson_ratio)); }

double Material::solid_lame_lambda() const {
  const double e = young_modulus, nu = poisson_ratio;
  return e * nu / ((1 + nu) * (1 - 2 * nu));
}

double Material::lame_lambda() const {
  const double lambda = solid_lame_lambda();
  if (plane == PlaneModel::strain) return lambda;
  const double mu = shear_modulus();
  return 2 * lambda * mu / (lambda + 2 * mu);
}

const SettingsSchema<Material>& material_schema() {
  static const SettingsSchema<Material> schema{
      "material",
      {required(number_key("young_modulus", &Material::young_modulus, ValueRange::positive(), "Pa",
                           "Young's modulus E")),
       required(number_key("poisson_ratio", &Material::poisson_ratio, ValueRange::open(-1, 0.5), "",
                           "Poisson's ratio nu")),
       required(
           number_key("density", &Material::density, ValueRange::positive(), "kg/m^3", "mass density rho")),
       number_key("thickness", &Material::thickness, ValueRange::positive(), "m",
                  "out of plane: a particle's mass and a traction's area"),
       word_key<Material, PlaneModel>("plane", &Material::plane,
                                      {{"strain", PlaneModel::strain}, {"stress", PlaneModel::stress}},
                                      "plane strain or plane stress Lame constants")}};
  return schema;
}

double Material::bending_modulus() const {
  const double nu = poisson_ratio;
  return plane == PlaneModel::strain ? young_modulus / (1 - nu * nu) : young_modulus;
}

}  // namespace mpstopo
