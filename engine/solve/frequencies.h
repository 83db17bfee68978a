// Natural frequencies of a body's linearised (small kinematics) model about the reference
// configuration, K q = omega^2 M q with M = diag(m, m, I) over the free dofs (diag(m, m, m, I, I,
// I) on the cubic lattice).
//
// - highest_frequency: sets the stable time step of symplectic Euler, dt < 2 / omega_max
//   (docs/MODEL.md section 3). Found by power iteration on M^-1 K with the force kernel itself, so it
//   includes the spin dofs (I = m l0^2 / 6), the stencil, the surface correction and the actual
//   surfaces of the body, not only the bulk. It works in columns of its own: the body is only
//   read.
// - lowest_frequency: the first mode, by inverse iteration with a sparse factorisation of K; it
//   scales the viscous damping ratio of a dynamic analysis. Needs supports against rigid motion.
#pragma once

#include "engine/model/body.h"

namespace mpstopo {

struct FrequencyEstimate {
  double omega = 0;  // rad/s
  int iterations = 0;
};

template <class Real, int Dimension>
FrequencyEstimate highest_frequency(const Body<Real, Dimension>& body, int iterations = 60);

// omega = 0 if the body has no supports that stop rigid motion.
template <class Real, int Dimension>
FrequencyEstimate lowest_frequency(const Body<Real, Dimension>& body, double relative_tolerance = 1e-10,
                                   int max_iterations = 200);

// The stability limit 2 / omega_max with a margin for the power iteration, which approaches
// omega_max from below: the returned limit is 2 / (1.02 omega_estimate).
template <class Real, int Dimension>
double stable_time_step(const Body<Real, Dimension>& body);

// The same from an estimate already made.
double stability_limit(const FrequencyEstimate& highest);

}  // namespace mpstopo
