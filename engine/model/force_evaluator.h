// One force evaluation of a body: the two passes of MODEL.md section 2, run by TBB over fixed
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

// The same for another state than the body's own, e.g. a search direction held in spare
// columns (small kinematics only: the linear model's forces are K times any vector). The
// results go to the body's force columns.
template <class Real>
void evaluate_forces_of(Body<Real>& body, const kernels::StateView<Real>& state,
                        KernelPath path = KernelPath::simd);

// Von Mises stress (18)-(19) of every particle from the current state.
template <class Real>
void evaluate_von_mises(Body<Real>& body, Kinematics kinematics);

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
