// One force evaluation of a body of either lattice: the two passes of docs/MODEL.md section 2
// (section 6 on the cubic lattice), run by TBB over fixed chunks of particles, with the
// kinematics and the kernel chosen once per call (not per bond).
#pragma once

#include <cstddef>
#include <type_traits>

#include "engine/model/body.h"
#include "kernels/kernel_views.h"

namespace mpstopo {

enum class KernelPath { scalar, simd };

// Particles per parallel task. A multiple of every SIMD width, so that each particle is
// computed by the same lanes whatever the number of threads.
inline constexpr std::size_t parallel_chunk = 1024;

// The columns the force passes of a lattice write.
template <class Real, int Dimension>
using ForceViewOf = std::conditional_t<Dimension == 2, kernels::ForceView<Real>, kernels::ForceView3<Real>>;

// The columns a body's own evaluation writes.
template <class Real, int Dimension>
ForceViewOf<Real, Dimension> force_view(Particles<Real, Dimension>& p) {
  if constexpr (Dimension == 3)
    return {p.sigma_m.data(), p.fx.data(), p.fy.data(), p.fz.data(), p.mx.data(), p.my.data(), p.mz.data()};
  else
    return {p.sigma_m.data(), p.fx.data(), p.fy.data(), p.torque.data()};
}

// Internal force, torque and hydrostatic stress of every particle from the current state. What
// the finite kinematics read of the rotation differs by lattice: on the square lattice the half
// angles, which this fills from theta first; on the cubic one the quaternions, which are the
// rotation itself in a dynamic run (it integrates them), so the caller fills them
// (evaluate_quaternions of a static state's rotation vectors).
template <class Real, int Dimension>
void evaluate_forces(Body<Real, Dimension>& body, Kinematics kinematics, KernelPath path = KernelPath::simd);

// The same passes for any state over the body's particles (for finite kinematics with its half
// angles or quaternions filled) into any columns, with the body's bonds: the body is not touched
// (engine/model/force_operator.h owns such columns).
template <class Real, int Dimension>
void evaluate_forces(const Body<Real, Dimension>& body, Kinematics kinematics,
                     const std::type_identity_t<StateViewOf<Real, Dimension>>& state,
                     const std::type_identity_t<ForceViewOf<Real, Dimension>>& out,
                     KernelPath path = KernelPath::simd);

// sin(theta/2) and 1 - cos(theta/2) of n rotations of the square lattice, under TBB.
template <class Real>
void evaluate_half_angles(std::size_t n, const Real* theta, Real* half_sin, Real* half_vers,
                          KernelPath path = KernelPath::simd);

// The quaternion of every particle's rotation vector (tx, ty, tz) into (qw, qx, qy, qz), under TBB.
template <class Real>
void evaluate_quaternions(Particles<Real, 3>& particles, KernelPath path = KernelPath::simd);

// How (18) makes a bond's von Mises stress of its normal stress vector (sx, sy) and shear ss:
// invariant, sqrt(sx^2 + sy^2 + 3 ss^2), the von Mises stress of the bond's own stress state, the
// same for a bond and its mirror image; printed, sqrt(sx^2 + sy^2 - sx sy + 3 ss^2) as the
// published text has it, whose sx sy changes sign with the bond's direction (docs/MODEL.md
// section 4). The cubic lattice has the invariant form only.
enum class BondVonMises { invariant, printed };

// Von Mises stress (18)-(19) of every particle from the current state (on the cubic lattice with
// its quaternions filled, as for evaluate_forces). The printed form on the cubic lattice throws
// std::invalid_argument.
template <class Real, int Dimension>
void evaluate_von_mises(Body<Real, Dimension>& body, Kinematics kinematics,
                        BondVonMises form = BondVonMises::invariant, KernelPath path = KernelPath::simd);

// Calls f(begin, end) for fixed chunks of [0, n) in parallel.
template <class F>
void for_each_chunk(std::size_t n, F&& f);

}  // namespace mpstopo

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace mpstopo {

template <class F>
void for_each_chunk(std::size_t n, F&& f) {
  const std::size_t chunks = (n + parallel_chunk - 1) / parallel_chunk;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c)
      f(c * parallel_chunk, std::min(n, (c + 1) * parallel_chunk));
  });
}

}  // namespace mpstopo
