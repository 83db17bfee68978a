#include "engine/model/residual.h"

#include <cmath>

namespace mpstopo {

template <class Real, int Dimension>
double residual_norm(const Body<Real, Dimension>& body, double load_scale) {
  const auto& p = body.particles;
  const double inv_l0 = 1 / body.spacing();
  return std::sqrt(deterministic_sum(body.size(), [&](std::size_t q) {
    double r[6];
    if constexpr (Dimension == 3) {
      r[0] = load_scale * p.load_x[q] + p.fx[q], r[1] = load_scale * p.load_y[q] + p.fy[q];
      r[2] = load_scale * p.load_z[q] + p.fz[q];
      r[3] = p.mx[q] * inv_l0, r[4] = p.my[q] * inv_l0, r[5] = p.mz[q] * inv_l0;
    } else {
      r[0] = load_scale * p.load_x[q] + p.fx[q], r[1] = load_scale * p.load_y[q] + p.fy[q];
      r[2] = p.torque[q] * inv_l0;
    }
    double s = 0;
    for (int d = 0; d < ParticleFlags<Dimension>::dofs; ++d)
      if (!p.is_fixed(q, d)) s += r[d] * r[d];
    return s;
  }));
}

template <class Real, int Dimension>
double load_norm(const Body<Real, Dimension>& body) {
  const auto& p = body.particles;
  return std::sqrt(deterministic_sum(body.size(), [&](std::size_t q) {
    double s = double(p.load_x[q]) * p.load_x[q] + double(p.load_y[q]) * p.load_y[q];
    if constexpr (Dimension == 3) s += double(p.load_z[q]) * p.load_z[q];
    return s;
  }));
}

template double residual_norm(const Body<float, 2>&, double);
template double residual_norm(const Body<double, 2>&, double);
template double residual_norm(const Body<float, 3>&, double);
template double residual_norm(const Body<double, 3>&, double);
template double load_norm(const Body<float, 2>&);
template double load_norm(const Body<double, 2>&);
template double load_norm(const Body<float, 3>&);
template double load_norm(const Body<double, 3>&);

}  // namespace mpstopo
