#include "engine/model/probe.h"

#include "engine/model/state_columns.h"

namespace mpstopo {

template <class Real, int Dimension>
std::vector<std::size_t> particles_in(const Body<Real, Dimension>& body, const Box<Dimension>& box) {
  std::vector<std::size_t> out;
  const double tolerance = 1e-9 * body.spacing();
  for (std::size_t p = 0; p < body.size(); ++p)
    if (box.contains(body.reference(p), tolerance)) out.push_back(p);
  return out;
}

template <class Real, int Dimension>
Vector<Dimension> mean_displacement(const Body<Real, Dimension>& body,
                                    const std::vector<std::size_t>& particles) {
  Vector<Dimension> sum{};
  const auto u = state_columns(body.particles);  // the displacement first
  for (const std::size_t q : particles)
    for (std::size_t d = 0; d < sum.size(); ++d) sum[d] += (*u[d])[q];
  for (double& s : sum) s /= particles.empty() ? 1.0 : double(particles.size());
  return sum;
}

template std::vector<std::size_t> particles_in(const Body<float, 2>&, const Box<2>&);
template std::vector<std::size_t> particles_in(const Body<double, 2>&, const Box<2>&);
template std::vector<std::size_t> particles_in(const Body<float, 3>&, const Box<3>&);
template std::vector<std::size_t> particles_in(const Body<double, 3>&, const Box<3>&);
template std::array<double, 2> mean_displacement(const Body<float, 2>&, const std::vector<std::size_t>&);
template std::array<double, 2> mean_displacement(const Body<double, 2>&, const std::vector<std::size_t>&);
template std::array<double, 3> mean_displacement(const Body<float, 3>&, const std::vector<std::size_t>&);
template std::array<double, 3> mean_displacement(const Body<double, 3>&, const std::vector<std::size_t>&);

}  // namespace mpstopo
