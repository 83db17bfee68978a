// Between the particle columns and vectors over the free unknowns (engine/model/dof_map.h), on
// either lattice.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "engine/model/body.h"
#include "engine/model/dof_map.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/residual.h"
#include "engine/model/state_columns.h"

namespace mpstopo {

// The state columns a solve changes, saved and restored.
template <class Real, int Dimension>
struct SavedState {
  std::array<Column<Real>, std::size_t(ParticleFlags<Dimension>::dofs)> q;

  // The saved state as the force passes read it (finite kinematics: without its half angles or
  // quaternions, which the reader fills).
  StateViewOf<Real, Dimension> view() const {
    if constexpr (Dimension == 3)
      return {q[0].data(), q[1].data(), q[2].data(), q[3].data(), q[4].data(), q[5].data()};
    else
      return {q[0].data(), q[1].data(), q[2].data(), nullptr, nullptr};
  }
  template <class Columns>
  void save(const Columns& p) {
    const auto from = state_columns(p);
    for (std::size_t d = 0; d < q.size(); ++d) q[d] = *from[d];
  }
  template <class Columns>
  void restore(Columns& p) const {
    const auto to = state_columns(p);
    for (std::size_t d = 0; d < q.size(); ++d) *to[d] = q[d];
  }
};

// load_scale x external + internal force (and torque) on the free unknowns.
template <class Real, int Dimension>
Eigen::VectorXd residual_vector(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs,
                                double load_scale) {
  const auto& p = body.particles;
  const auto f = force_columns(p);
  const auto load = load_columns(p);
  Eigen::VectorXd r(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q)
    for (int d = 0; d < dofs.dofs; ++d)
      if (const int e = dofs.at(q, d); e >= 0)
        r[e] = d < Dimension ? load_scale * (*load[d])[q] + (*f[std::size_t(d)])[q]
                             : double((*f[std::size_t(d)])[q]);
  return r;
}

// out = scale x the internal force (and torque) of a ForceOperator's evaluation on the free
// unknowns, into out's own storage.
template <class Real, int Dimension>
void internal_force_into(const ForceOperator<Real, Dimension>& p, const DofMap<Dimension>& dofs, double scale,
                         Eigen::VectorXd& out) {
  out.resize(dofs.count);
  const auto f = force_columns(p);
  for_each_chunk(p.body().size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      for (int d = 0; d < dofs.dofs; ++d)
        if (const int e = dofs.at(q, d); e >= 0) out[e] = scale * (*f[std::size_t(d)])[q];
  });
}

// out += scale x the internal force (and torque) of a ForceOperator's evaluation on the free
// unknowns.
template <class Real, int Dimension>
void add_internal_force(const ForceOperator<Real, Dimension>& p, const DofMap<Dimension>& dofs, double scale,
                        Eigen::VectorXd& out) {
  const auto f = force_columns(p);
  for_each_chunk(p.body().size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      for (int d = 0; d < dofs.dofs; ++d)
        if (const int e = dofs.at(q, d); e >= 0) out[e] += scale * double((*f[std::size_t(d)])[q]);
  });
}

// The Newton norm of a vector over the free unknowns, torques divided by l0: residual_norm
// (engine/model/residual.h) of the residual the vector holds, to the bit.
template <class Real, int Dimension>
double newton_norm(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs,
                   const Eigen::VectorXd& v) {
  const double inv_l0 = 1 / body.spacing();
  return std::sqrt(deterministic_sum(body.size(), [&](std::size_t q) {
    double s = 0;
    for (int d = 0; d < dofs.dofs; ++d)
      if (const int e = dofs.at(q, d); e >= 0) {
        const double x = d < Dimension ? v[e] : v[e] * inv_l0;
        s += x * x;
      }
    return s;
  }));
}

// state = from + alpha dq on the free unknowns, from elsewhere; of a body's particles or of a
// ForceOperator.
template <class Columns, class Real, int Dimension>
void set_state(Columns& p, const DofMap<Dimension>& dofs, const SavedState<Real, Dimension>& from,
               const Eigen::VectorXd& dq, double alpha) {
  const auto to = state_columns(p);
  for_each_chunk(from.q[0].size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q)
      for (int d = 0; d < dofs.dofs; ++d) {
        const int e = dofs.at(q, d);
        (*to[std::size_t(d)])[q] = Real(from.q[std::size_t(d)][q] + (e >= 0 ? alpha * dq[e] : 0.0));
      }
  });
}

// |dq| with rotations scaled by l0, so that every component is a length; and the largest such
// component.
template <class Real, int Dimension>
double scaled_norm(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs,
                   const Eigen::VectorXd& dq, bool max_norm = false) {
  double sum = 0, largest = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    for (int dof = 0; dof < dofs.dofs; ++dof)
      if (const int e = dofs.at(q, dof); e >= 0) {
        const double v = dof < Dimension ? dq[e] : dq[e] * body.spacing();
        sum += v * v;
        largest = std::max(largest, std::abs(v));
      }
  return max_norm ? largest : std::sqrt(sum);
}

// The largest free component of the state (displacement, rotation x l0), the norm of scaled_norm.
template <class Real, int Dimension>
double state_max_norm(const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs) {
  const auto q = state_columns(body.particles);
  double largest = 0;
  for (std::size_t p = 0; p < body.size(); ++p)
    for (int d = 0; d < dofs.dofs; ++d)
      if (dofs.at(p, d) >= 0) {
        const double v = double((*q[std::size_t(d)])[p]);
        largest = std::max(largest, std::abs(d < Dimension ? v : v * body.spacing()));
      }
  return largest;
}

}  // namespace mpstopo
