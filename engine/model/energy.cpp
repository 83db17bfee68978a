#include "engine/model/energy.h"

#include "engine/model/residual.h"
#include "kernels/force_kernels_scalar.h"

namespace mpstopo {

template <class Real>
double kinetic_energy(const Body<Real, 2>& body) {
  const auto& p = body.particles;
  const double m = body.mass(), inertia = body.spin_inertia();
  return 0.5 * deterministic_sum(body.size(), [&](std::size_t q) {
           return m * (double(p.vx[q]) * p.vx[q] + double(p.vy[q]) * p.vy[q]) +
                  inertia * double(p.omega[q]) * p.omega[q];
         });
}

template <class Real>
double strain_energy(const Body<Real, 2>& body, Kinematics kinematics) {
  const auto state = body.state_view();
  const auto bonds = body.bond_view();
  const double lambda = body.material().lame_lambda();
  const double volume = body.spacing() * body.spacing() * body.material().thickness;
  return deterministic_sum(body.size(), [&](std::size_t i) {
    double deviatoric = 0, trace = 0;
    for (int k = 0; k < bonds.slots; ++k) {
      const std::size_t at = std::size_t(k) * bonds.stride + i;
      const double g = bonds.pair_factor[at];
      if (g == 0) continue;
      const auto& c = bonds.slot[k];
      const std::size_t j = std::size_t(bonds.neighbour[at]);
      const auto b = kinematics == Kinematics::finite
                         ? kernels::scalar::bond_at<Kinematics::finite>(state, c, i, j)
                         : kernels::scalar::bond_at<Kinematics::small>(state, c, i, j);
      // Each pair is seen from both ends: a quarter of g K_dev |u|^2 from each.
      deviatoric += 0.25 * g * c.dev_stiffness * (double(b.ux) * b.ux + double(b.uy) * b.uy);
      const double strain = kinematics == Kinematics::finite
                                ? kernels::scalar::normal_strain<Kinematics::finite>(b, c)
                                : kernels::scalar::normal_strain<Kinematics::small>(b, c);
      trace += double(c.strain_weight) / lambda * strain;  // (d / n0) w (u . e) / |r0|
    }
    return deviatoric + 0.5 * lambda * volume * trace * trace;
  });
}

template <class Real>
Momenta momenta(const Body<Real, 2>& body) {
  const auto& p = body.particles;
  const double m = body.mass(), inertia = body.spin_inertia();
  Momenta out;
  out.linear[0] = m * deterministic_sum(body.size(), [&](std::size_t q) { return double(p.vx[q]); });
  out.linear[1] = m * deterministic_sum(body.size(), [&](std::size_t q) { return double(p.vy[q]); });
  out.angular = deterministic_sum(body.size(), [&](std::size_t q) {
    const double x = body.x0(q) + p.ux[q], y = body.y0(q) + p.uy[q];
    return m * (x * p.vy[q] - y * p.vx[q]) + inertia * p.omega[q];
  });
  return out;
}

template <class Real>
double load_work(const Body<Real, 2>& body) {
  const auto& p = body.particles;
  return deterministic_sum(body.size(), [&](std::size_t q) {
    return double(p.load_x[q]) * p.ux[q] + double(p.load_y[q]) * p.uy[q];
  });
}

template <class Real>
double load_work(const Body<Real, 3>& body) {
  const auto& p = body.particles;
  return deterministic_sum(body.size(), [&](std::size_t q) {
    return double(p.load_x[q]) * p.ux[q] + double(p.load_y[q]) * p.uy[q] + double(p.load_z[q]) * p.uz[q];
  });
}

template double kinetic_energy(const Body<float, 2>&);
template double kinetic_energy(const Body<double, 2>&);
template double strain_energy(const Body<float, 2>&, Kinematics);
template double strain_energy(const Body<double, 2>&, Kinematics);
template Momenta momenta(const Body<float, 2>&);
template Momenta momenta(const Body<double, 2>&);
template double load_work(const Body<float, 2>&);
template double load_work(const Body<double, 2>&);
template double load_work(const Body<float, 3>&);
template double load_work(const Body<double, 3>&);

}  // namespace mpstopo
