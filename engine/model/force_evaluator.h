// One force evaluation of a body: the two passes of docs/MODEL.md section 2, run by TBB over fixed
// chunks of particles, with the kinematics and the kernel chosen once per call (not per bond).
#pragma once

#include <cstddef>

#include "engine/model/body.h"
#include "kernels/bond_model.h"

namespace mpstopo {

enum class KernelPath { scalar, simd };

// Particles per parallel task. A multiple of every SIMD width, so that each particle is
// computed by the same lanes whatever the number of threads.
inline constexpr std::size_t parallel_chunk = 1024;

// Internal force, torque and hydrostatic stress of every particle from the current state
// (ux, uy, theta); fills half_sin/half_vers first for finite kinematics.
template <class Real>
void evaluate_forces(Body<Real>& body, Kinematics kinematics, KernelPath path = KernelPath::simd);

// The same passes for any state over the body's particles (for finite kinematics with its half
// angles filled, evaluate_half_angles) into any columns, with the body's bonds: the body is
// not touched (engine/model/force_operator.h owns such columns).
template <class Real>
void evaluate_forces(const Body<Real>& body, Kinematics kinematics, const kernels::StateView<Real>& state,
                     const kernels::ForceView<Real>& out, KernelPath path = KernelPath::simd);

// sin(theta/2) and 1 - cos(theta/2) of n rotations, under TBB.
template <class Real>
void evaluate_half_angles(std::size_t n, const Real* theta, Real* half_sin, Real* half_vers,
                          KernelPath path = KernelPath::simd);

// How (18) makes a bond's von Mises stress of its normal stress vector (sx, sy) and shear ss:
// invariant, sqrt(sx^2 + sy^2 + 3 ss^2), the von Mises stress of the bond's own stress state, the
// same for a bond and its mirror image; printed, sqrt(sx^2 + sy^2 - sx sy + 3 ss^2) as the
// published text has it, whose sx sy changes sign with the bond's direction (docs/MODEL.md
// section 4).
enum class BondVonMises { invariant, printed };

// Von Mises stress (18)-(19) of every particle from the current state.
template <class Real>
void evaluate_von_mises(Body<Real>& body, Kinematics kinematics, BondVonMises form = BondVonMises::invariant);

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
