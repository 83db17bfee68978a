#include "engine/model/force_evaluator_3d.h"

#include "engine/model/simd_dispatch.h"

namespace mpstopo {

template <class Real>
void evaluate_quaternions(Particles3<Real>& p, KernelPath path) {
  const auto& table = kernel_table<Real>(path);
  for_each_chunk(p.size(), [&](std::size_t begin, std::size_t end) {
    table.quaternions(p.tx.data(), p.ty.data(), p.tz.data(), begin, end, p.qw.data(), p.qx.data(),
                      p.qy.data(), p.qz.data());
  });
}

template <class Real>
void evaluate_forces(const Body3<Real>& body, Kinematics kinematics, const kernels::StateView3<Real>& state,
                     const kernels::ForceView3<Real>& out, KernelPath path) {
  const auto& table = kernel_table<Real>(path);
  const int k = int(kinematics);
  const auto bonds = body.bond_view();
  // Pass 2 reads sigma_m of neighbours in other chunks: the passes are two parallel loops.
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    table.hydrostatic3[k](state, bonds, begin, end, out.sigma_m);
  });
  for_each_chunk(body.size(),
                 [&](std::size_t begin, std::size_t end) { table.force3[k](state, bonds, out, begin, end); });
}

template <class Real>
void evaluate_forces(Body3<Real>& body, Kinematics kinematics, KernelPath path) {
  evaluate_forces(body, kinematics, body.state_view(), force_view(body.particles), path);
}

template <class Real>
void evaluate_von_mises(Body3<Real>& body, Kinematics kinematics, KernelPath path) {
  const auto& table = kernel_table<Real>(path);
  const auto state = body.state_view();
  const auto bonds = body.bond_view();
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    table.von_mises3[int(kinematics)](state, bonds, begin, end, body.particles.von_mises.data());
  });
}

template void evaluate_quaternions(Particles3<float>&, KernelPath);
template void evaluate_quaternions(Particles3<double>&, KernelPath);
template void evaluate_forces(const Body3<float>&, Kinematics, const kernels::StateView3<float>&,
                              const kernels::ForceView3<float>&, KernelPath);
template void evaluate_forces(const Body3<double>&, Kinematics, const kernels::StateView3<double>&,
                              const kernels::ForceView3<double>&, KernelPath);
template void evaluate_forces(Body3<float>&, Kinematics, KernelPath);
template void evaluate_forces(Body3<double>&, Kinematics, KernelPath);
template void evaluate_von_mises(Body3<float>&, Kinematics, KernelPath);
template void evaluate_von_mises(Body3<double>&, Kinematics, KernelPath);

}  // namespace mpstopo
