#include "engine/model/probe.h"

namespace mpstopo {

template <class Real>
std::vector<std::size_t> particles_in(const Body<Real>& body, const Box& box) {
  std::vector<std::size_t> out;
  const double tol = 1e-9 * body.spacing();
  for (std::size_t p = 0; p < body.size(); ++p)
    if (box.contains(body.x0(p), body.y0(p), tol)) out.push_back(p);
  return out;
}

template <class Real>
std::array<double, 2> probe_displacement(const Body<Real>& body, const ProbeSelection& probe) {
  double x = 0, y = 0;
  for (std::size_t q : probe.particles) {
    x += body.particles.ux[q];
    y += body.particles.uy[q];
  }
  const double n = double(probe.particles.size());
  return {x / n, y / n};
}

template std::vector<std::size_t> particles_in(const Body<float>&, const Box&);
template std::vector<std::size_t> particles_in(const Body<double>&, const Box&);
template std::array<double, 2> probe_displacement(const Body<float>&, const ProbeSelection&);
template std::array<double, 2> probe_displacement(const Body<double>&, const ProbeSelection&);

}  // namespace mpstopo
