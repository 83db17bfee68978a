// The out-of-balance force of a static solve and its norm.
//
// The residual of a free dof is external + internal force (or torque). Torques are divided by
// l0 so that every component is a force; fixed dofs carry reactions and do not count.
//   |residual| = sqrt( sum_free (Rx^2 + Ry^2) + sum_free (Rtheta / l0)^2 )
// (on the cubic lattice with Rz and the three torques). A static solve has converged when
// |residual| <= tolerance * |external force|, with
//   |external force| = sqrt( sum_p (load_x^2 + load_y^2 [+ load_z^2]) ).
#pragma once

#include "engine/model/body.h"

namespace mpstopo {

template <class Real, int Dimension>
double residual_norm(const Body<Real, Dimension>& body, double load_scale);

template <class Real, int Dimension>
double load_norm(const Body<Real, Dimension>& body);

// Sum over particles of a per-particle value, in a fixed order whatever the thread count.
template <class F>
double deterministic_sum(std::size_t n, F&& value_of);

}  // namespace mpstopo

#include <vector>

#include "engine/model/force_evaluator.h"

namespace mpstopo {

template <class F>
double deterministic_sum(std::size_t n, F&& value_of) {
  const std::size_t chunks = (n + parallel_chunk - 1) / parallel_chunk;
  std::vector<double> partial(chunks, 0.0);
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    double s = 0;
    for (std::size_t p = begin; p < end; ++p) s += value_of(p);
    partial[begin / parallel_chunk] = s;
  });
  double total = 0;
  for (const double s : partial) total += s;
  return total;
}

}  // namespace mpstopo
