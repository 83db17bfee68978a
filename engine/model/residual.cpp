#include "engine/model/residual.h"

#include <cmath>

namespace mpstopo {

template <class Real>
double residual_norm(const Body<Real>& body, double load_scale) {
  const auto& p = body.particles;
  const double inv_l0 = 1 / body.spacing();
  const double sum = deterministic_sum(body.size(), [&](std::size_t q) {
    const double rx = p.is_fixed(q, 0) ? 0 : load_scale * p.load_x[q] + p.fx[q];
    const double ry = p.is_fixed(q, 1) ? 0 : load_scale * p.load_y[q] + p.fy[q];
    const double rt = p.is_fixed(q, 2) ? 0 : p.torque[q] * inv_l0;
    return rx * rx + ry * ry + rt * rt;
  });
  return std::sqrt(sum);
}

template <class Real>
double load_norm(const Body<Real>& body) {
  const auto& p = body.particles;
  return std::sqrt(deterministic_sum(body.size(), [&](std::size_t q) {
    return double(p.load_x[q]) * p.load_x[q] + double(p.load_y[q]) * p.load_y[q];
  }));
}

template double residual_norm(const Body<float>&, double);
template double residual_norm(const Body<double>&, double);
template double load_norm(const Body<float>&);
template double load_norm(const Body<double>&);

}  // namespace mpstopo
