#include "engine/model/material.h"

namespace mpstopo {

double Material::shear_modulus() const { return young_modulus / (2 * (1 + poisson_ratio)); }

double Material::lame_lambda() const {
  const double e = young_modulus, nu = poisson_ratio;
  const double lambda = e * nu / ((1 + nu) * (1 - 2 * nu));
  if (plane == PlaneModel::strain) return lambda;
  const double mu = shear_modulus();
  return 2 * lambda * mu / (lambda + 2 * mu);
}

double Material::bending_modulus() const {
  const double nu = poisson_ratio;
  return plane == PlaneModel::strain ? young_modulus / (1 - nu * nu) : young_modulus;
}

}  // namespace mpstopo
