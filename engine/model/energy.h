// Energies and momenta of a body, for balances in tests and in the summary.
//
// Strain energy: the deviatoric bond part sum_pairs 1/2 g K_dev |u_ij|^2 and the volumetric part
// sum_i (lambda V / 2) tr_i^2, tr_i = (d / n0) sum_j w (u_ij . e_ij) / |r0| the trace of (7).
// For small kinematics the forces are exactly minus its gradient. For finite kinematics the
// paper's forces are not the gradient of an energy (the hydrostatic term is not), so the sum is
// the natural measure whose drift a dynamic run shows.
#pragma once

#include <array>

#include "engine/model/body.h"

namespace mpstopo {

struct Momenta {
  std::array<double, 2> linear{};  // sum m v
  double angular = 0;              // sum m (x × v) + I omega, about the origin, current positions
};

template <class Real>
double kinetic_energy(const Body<Real, 2>& body);

// Needs the half angles of the current state for finite kinematics (evaluate_forces sets them).
template <class Real>
double strain_energy(const Body<Real, 2>& body, Kinematics kinematics);

template <class Real>
Momenta momenta(const Body<Real, 2>& body);

// Work of the dead loads on the current displacement: sum load . u.
template <class Real>
double load_work(const Body<Real, 2>& body);
// The same on the cubic lattice.
template <class Real>
double load_work(const Body<Real, 3>& body);

}  // namespace mpstopo
