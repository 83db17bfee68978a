#include "engine/model/conditions_3d.h"

namespace mpstopo {

template <class Real>
std::vector<std::size_t> particles_in(const Body3<Real>& body, const Box3& box) {
  std::vector<std::size_t> out;
  const double tolerance = 1e-9 * body.spacing();
  for (std::size_t p = 0; p < body.size(); ++p)
    if (box.contains(body.x0(p), body.y0(p), body.z0(p), tolerance)) out.push_back(p);
  return out;
}

template <class Real>
std::size_t fix(Body3<Real>& body, const Box3& box, unsigned unknowns) {
  const auto selected = particles_in(body, box);
  for (const std::size_t p : selected) body.particles.flags[p] |= std::uint8_t(unknowns & fixed_dof_3d);
  return selected.size();
}

template <class Real>
std::size_t apply_force(Body3<Real>& body, const Box3& box, const std::array<double, 3>& force) {
  const auto selected = particles_in(body, box);
  auto& p = body.particles;
  for (const std::size_t q : selected) {
    p.load_x[q] += Real(force[0] / double(selected.size()));
    p.load_y[q] += Real(force[1] / double(selected.size()));
    p.load_z[q] += Real(force[2] / double(selected.size()));
    p.flags[q] |= loaded_3d;
  }
  return selected.size();
}

template <class Real>
std::array<double, 3> mean_displacement(const Body3<Real>& body, const std::vector<std::size_t>& particles) {
  std::array<double, 3> sum{0, 0, 0};
  for (const std::size_t q : particles) {
    sum[0] += body.particles.ux[q];
    sum[1] += body.particles.uy[q];
    sum[2] += body.particles.uz[q];
  }
  for (double& s : sum) s /= particles.empty() ? 1.0 : double(particles.size());
  return sum;
}

template std::vector<std::size_t> particles_in(const Body3<float>&, const Box3&);
template std::vector<std::size_t> particles_in(const Body3<double>&, const Box3&);
template std::size_t fix(Body3<float>&, const Box3&, unsigned);
template std::size_t fix(Body3<double>&, const Box3&, unsigned);
template std::size_t apply_force(Body3<float>&, const Box3&, const std::array<double, 3>&);
template std::size_t apply_force(Body3<double>&, const Box3&, const std::array<double, 3>&);
template std::array<double, 3> mean_displacement(const Body3<float>&, const std::vector<std::size_t>&);
template std::array<double, 3> mean_displacement(const Body3<double>&, const std::vector<std::size_t>&);

}  // namespace mpstopo
