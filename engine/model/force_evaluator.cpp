#include "engine/model/force_evaluator.h"

#include <stdexcept>

#include "engine/model/checks.h"
#include "engine/model/simd_dispatch.h"

namespace mpstopo {

template <class Real, int Dimension>
void evaluate_forces(const Body<Real, Dimension>& body, Kinematics kinematics,
                     const std::type_identity_t<StateViewOf<Real, Dimension>>& state,
                     const std::type_identity_t<ForceViewOf<Real, Dimension>>& out, KernelPath path) {
  MPSTOPO_ASSERT(body.bonds.stride == body.size(),
                 "the bond table is of another particle count: call rebuild_bonds() after fill() or after "
                 "changing the particles");
  const auto& table = kernel_table<Real>(path);
  const std::size_t n = body.size();
  const int kin = int(kinematics);
  const auto bonds = body.bond_view();
  // Pass 2 reads sigma_m of neighbours in other chunks: the passes are two parallel loops.
  if constexpr (Dimension == 3) {
    for_each_chunk(
        n, [&](std::size_t b, std::size_t e) { table.hydrostatic3[kin](state, bonds, b, e, out.sigma_m); });
    for_each_chunk(n, [&](std::size_t b, std::size_t e) { table.force3[kin](state, bonds, out, b, e); });
  } else {
    for_each_chunk(
        n, [&](std::size_t b, std::size_t e) { table.hydrostatic[kin](state, bonds, b, e, out.sigma_m); });
    for_each_chunk(n, [&](std::size_t b, std::size_t e) {
      table.force[kin](state, bonds, out.sigma_m, b, e, out.fx, out.fy, out.torque);
    });
  }
}

template <class Real, int Dimension>
void evaluate_forces(Body<Real, Dimension>& body, Kinematics kinematics, KernelPath path) {
  auto& p = body.particles;
  if constexpr (Dimension == 2)
    if (kinematics == Kinematics::finite)
      evaluate_half_angles(body.size(), p.theta.data(), p.half_sin.data(), p.half_vers.data(), path);
  evaluate_forces(body, kinematics, body.state_view(), force_view(p), path);
}

template <class Real>
void evaluate_half_angles(std::size_t n, const Real* theta, Real* half_sin, Real* half_vers,
                          KernelPath path) {
  const auto f = kernel_table<Real>(path).half_angles;
  for_each_chunk(n, [&](std::size_t b, std::size_t e) { f(theta, b, e, half_sin, half_vers); });
}

template <class Real>
void evaluate_quaternions(Particles<Real, 3>& p, KernelPath path) {
  const auto& table = kernel_table<Real>(path);
  for_each_chunk(p.size(), [&](std::size_t begin, std::size_t end) {
    table.quaternions(p.tx.data(), p.ty.data(), p.tz.data(), begin, end, p.qw.data(), p.qx.data(),
                      p.qy.data(), p.qz.data());
  });
}

template <class Real, int Dimension>
void evaluate_von_mises(Body<Real, Dimension>& body, Kinematics kinematics, BondVonMises form,
                        KernelPath path) {
  auto& p = body.particles;
  const auto bonds = body.bond_view();
  const int kin = int(kinematics);
  if constexpr (Dimension == 3) {
    if (form != BondVonMises::invariant)
      throw std::invalid_argument("evaluate_von_mises: only the invariant form on the cubic lattice");
    const auto state = body.state_view();
    const auto pass = kernel_table<Real>(path).von_mises3[kin];
    for_each_chunk(body.size(),
                   [&](std::size_t b, std::size_t e) { pass(state, bonds, b, e, p.von_mises.data()); });
  } else {
    // The half angles by the scalar kernel: the von Mises stresses the designs were made with.
    if (kinematics == Kinematics::finite)
      evaluate_half_angles(body.size(), p.theta.data(), p.half_sin.data(), p.half_vers.data(),
                           KernelPath::scalar);
    const auto state = body.state_view();
    const auto pass = kernel_table<Real>(path).von_mises[kin];
    const Real cross = form == BondVonMises::printed ? Real(1) : Real(0);
    for_each_chunk(body.size(), [&](std::size_t b, std::size_t e) {
      pass(state, bonds, b, e, cross, p.von_mises.data());
    });
  }
}

#define MPSTOPO_FORCES(Real, D)                                                                \
  template void evaluate_forces(const Body<Real, D>&, Kinematics, const StateViewOf<Real, D>&, \
                                const ForceViewOf<Real, D>&, KernelPath);                      \
  template void evaluate_forces(Body<Real, D>&, Kinematics, KernelPath);                       \
  template void evaluate_von_mises(Body<Real, D>&, Kinematics, BondVonMises, KernelPath);
MPSTOPO_FORCES(float, 2)
MPSTOPO_FORCES(double, 2)
MPSTOPO_FORCES(float, 3)
MPSTOPO_FORCES(double, 3)
#undef MPSTOPO_FORCES
template void evaluate_half_angles(std::size_t, const float*, float*, float*, KernelPath);
template void evaluate_half_angles(std::size_t, const double*, double*, double*, KernelPath);
template void evaluate_quaternions(Particles<float, 3>&, KernelPath);
template void evaluate_quaternions(Particles<double, 3>&, KernelPath);

}  // namespace mpstopo
