#include "engine/model/conditions.h"

#include <cstdint>

#include "engine/model/probe.h"
#include "engine/model/state_columns.h"

namespace mpstopo {
namespace {

// Adds load x share to each particle of `chosen`, and marks it loaded.
template <class Real, int Dimension>
void add_load(Body<Real, Dimension>& body, const std::vector<std::size_t>& chosen,
              const Vector<Dimension>& load, double share) {
  auto& p = body.particles;
  const auto columns = load_columns(p);
  for (std::size_t q : chosen) {
    for (std::size_t d = 0; d < std::size_t(Dimension); ++d) (*columns[d])[q] += Real(load[d] * share);
    p.flags[q] |= ParticleFlags<Dimension>::loaded;
  }
}

}  // namespace

template <class Real, int Dimension>
std::size_t fix(Body<Real, Dimension>& body, const Box<Dimension>& box, unsigned unknowns) {
  const auto chosen = particles_in(body, box);
  const auto f = std::uint8_t(unknowns & ParticleFlags<Dimension>::support);
  for (std::size_t q : chosen) body.particles.flags[q] |= f;
  return chosen.size();
}

template <class Real, int Dimension>
std::size_t apply_force(Body<Real, Dimension>& body, const Box<Dimension>& box,
                        const Vector<Dimension>& force, std::size_t shared_by) {
  const auto chosen = particles_in(body, box);
  if (chosen.empty()) return 0;
  const double n = double(shared_by > 0 ? shared_by : chosen.size());
  if constexpr (Dimension == 3) {
    // The cubic lattice's loads have been shared by dividing by n, the square lattice's by
    // multiplying by 1/n: the two can differ in the last bit, and a design follows from
    // comparisons of stresses, so each lattice keeps the rounding its designs were made with.
    auto& p = body.particles;
    const auto columns = load_columns(p);
    for (std::size_t q : chosen) {
      for (std::size_t d = 0; d < 3; ++d) (*columns[d])[q] += Real(force[d] / n);
      p.flags[q] |= ParticleFlags<3>::loaded;
    }
  } else {
    add_load(body, chosen, force, 1.0 / n);
  }
  return chosen.size();
}

template <class Real>
std::size_t apply_traction(Body<Real, 2>& body, const Box<2>& box, const std::array<double, 2>& traction) {
  const auto chosen = particles_in(body, box);
  add_load(body, chosen, traction, body.spacing() * body.material().thickness);
  return chosen.size();
}

template <class Real, int Dimension>
void clear_conditions(Body<Real, Dimension>& body) {
  auto& p = body.particles;
  const auto columns = load_columns(p);
  for (std::size_t q = 0; q < body.size(); ++q) {
    p.flags[q] &= ParticleFlags<Dimension>::frozen;
    for (Column<Real>* c : columns) (*c)[q] = Real(0);
  }
}

#define MPSTOPO_CONDITIONS(Real, D)                                                               \
  template std::size_t fix(Body<Real, D>&, const Box<D>&, unsigned);                              \
  template std::size_t apply_force(Body<Real, D>&, const Box<D>&, const Vector<D>&, std::size_t); \
  template void clear_conditions(Body<Real, D>&);
MPSTOPO_CONDITIONS(float, 2)
MPSTOPO_CONDITIONS(double, 2)
MPSTOPO_CONDITIONS(float, 3)
MPSTOPO_CONDITIONS(double, 3)
#undef MPSTOPO_CONDITIONS
template std::size_t apply_traction(Body<float, 2>&, const Box<2>&, const std::array<double, 2>&);
template std::size_t apply_traction(Body<double, 2>&, const Box<2>&, const std::array<double, 2>&);

}  // namespace mpstopo
