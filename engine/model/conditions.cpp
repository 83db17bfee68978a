#include "engine/model/conditions.h"

#include <cstdint>

#include "engine/model/probe.h"

namespace mpstopo {
namespace {

// Adds load x share to each particle of `chosen`, and marks it loaded.
template <class Real>
void add_load(Body<Real>& body, const std::vector<std::size_t>& chosen, double x, double y, double share) {
  auto& p = body.particles;
  for (std::size_t q : chosen) {
    p.load_x[q] += Real(x * share);
    p.load_y[q] += Real(y * share);
    p.flags[q] |= loaded;
  }
}

}  // namespace

template <class Real>
std::size_t fix(Body<Real>& body, const Box& box, Fixity fixity) {
  const auto chosen = particles_in(body, box);
  const std::uint8_t f = std::uint8_t((fixity.x ? fixed_x : 0) | (fixity.y ? fixed_y : 0) |
                                      (fixity.rotation ? fixed_rotation : 0));
  for (std::size_t q : chosen) body.particles.flags[q] |= f;
  return chosen.size();
}

template <class Real>
std::size_t apply_force(Body<Real>& body, const Box& box, double fx, double fy) {
  const auto chosen = particles_in(body, box);
  if (!chosen.empty()) add_load(body, chosen, fx, fy, 1.0 / double(chosen.size()));
  return chosen.size();
}

template <class Real>
std::size_t apply_traction(Body<Real>& body, const Box& box, double tx, double ty) {
  const auto chosen = particles_in(body, box);
  add_load(body, chosen, tx, ty, body.spacing() * body.material().thickness);
  return chosen.size();
}

template <class Real>
void clear_conditions(Body<Real>& body) {
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    p.flags[q] &= std::uint8_t(frozen);
    p.load_x[q] = p.load_y[q] = Real(0);
  }
}

template std::size_t fix(Body<float>&, const Box&, Fixity);
template std::size_t fix(Body<double>&, const Box&, Fixity);
template std::size_t apply_force(Body<float>&, const Box&, double, double);
template std::size_t apply_force(Body<double>&, const Box&, double, double);
template std::size_t apply_traction(Body<float>&, const Box&, double, double);
template std::size_t apply_traction(Body<double>&, const Box&, double, double);
template void clear_conditions(Body<float>&);
template void clear_conditions(Body<double>&);

}  // namespace mpstopo
