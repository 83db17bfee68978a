// Natural frequencies of a body on the cubic lattice about the reference configuration (small
// kinematics), K q = omega^2 M q with M = diag(m, m, m, I, I, I): engine/solve/frequencies.h in 3D.
#pragma once

#include "engine/model/body_3d.h"
#include "engine/solve/frequencies.h"

namespace mpstopo {

// By power iteration on M^-1 K with the force kernel (the body's state is saved and restored).
template <class Real>
FrequencyEstimate highest_frequency(Body3<Real>& body, int iterations = 60);

// The first mode by inverse iteration with a sparse factorisation of K; omega = 0 if the
// supports do not stop rigid motion.
template <class Real>
FrequencyEstimate lowest_frequency(const Body3<Real>& body, double relative_tolerance = 1e-10,
                                   int max_iterations = 200);

// 2 / (1.02 omega_max): the stability limit of symplectic Euler with the power iteration's margin.
template <class Real>
double stable_time_step(Body3<Real>& body);

}  // namespace mpstopo
