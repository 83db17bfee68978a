// Between the particle columns and vectors over the free dofs (engine/model/tangent.h's DofMap).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/force_operator.h"
#include "engine/model/tangent.h"

namespace mpstopo {

// The state columns a solve changes, saved and restored.
template <class Real>
struct SavedState {
  Column<Real> ux, uy, theta;
  kernels::StateView<Real> view() const { return {ux.data(), uy.data(), theta.data(), nullptr, nullptr}; }
  void save(const Particles<Real>& p) {
    ux = p.ux;
    uy = p.uy;
    theta = p.theta;
  }
  void restore(Particles<Real>& p) const {
    p.ux = ux;
    p.uy = uy;
    p.theta = theta;
  }
};

// load_scale x external + internal force (and torque) on the free dofs.
template <class Real>
Eigen::VectorXd residual_vector(const Body<Real>& body, const DofMap& dofs, double load_scale) {
  const auto& p = body.particles;
  Eigen::VectorXd r(dofs.count);
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (const int e = dofs.at(q, 0); e >= 0) r[e] = load_scale * p.load_x[q] + p.fx[q];
    if (const int e = dofs.at(q, 1); e >= 0) r[e] = load_scale * p.load_y[q] + p.fy[q];
    if (const int e = dofs.at(q, 2); e >= 0) r[e] = p.torque[q];
  }
  return r;
}

// out = scale x the internal force (and torque) of a ForceOperator's evaluation on the free dofs,
// into out's own storage.
template <class Real>
void internal_force_into(const ForceOperator<Real>& p, const DofMap& dofs, double scale,
                         Eigen::VectorXd& out) {
  out.resize(dofs.count);
  for_each_chunk(p.body().size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      if (const int e = dofs.at(q, 0); e >= 0) out[e] = scale * p.fx[q];
      if (const int e = dofs.at(q, 1); e >= 0) out[e] = scale * p.fy[q];
      if (const int e = dofs.at(q, 2); e >= 0) out[e] = scale * p.torque[q];
    }
  });
}

// state = from + alpha dq on the free dofs, from elsewhere; of a body's particles or of a
// ForceOperator.
template <class Columns, class Real>
void set_state(Columns& p, const DofMap& dofs, const SavedState<Real>& from, const Eigen::VectorXd& dq,
               double alpha) {
  for_each_chunk(from.ux.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const int ex = dofs.at(q, 0), ey = dofs.at(q, 1), et = dofs.at(q, 2);
      p.ux[q] = Real(from.ux[q] + (ex >= 0 ? alpha * dq[ex] : 0.0));
      p.uy[q] = Real(from.uy[q] + (ey >= 0 ? alpha * dq[ey] : 0.0));
      p.theta[q] = Real(from.theta[q] + (et >= 0 ? alpha * dq[et] : 0.0));
    }
  });
}

// |dq| with rotations scaled by l0, so that every component is a length; and the largest such
// component.
template <class Real>
double scaled_norm(const Body<Real>& body, const DofMap& dofs, const Eigen::VectorXd& dq,
                   bool max_norm = false) {
  double sum = 0, largest = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    for (int dof = 0; dof < 3; ++dof)
      if (const int e = dofs.at(q, dof); e >= 0) {
        const double v = dof < 2 ? dq[e] : dq[e] * body.spacing();
        sum += v * v;
        largest = std::max(largest, std::abs(v));
      }
  return max_norm ? largest : std::sqrt(sum);
}

// The largest free component of the state (ux, uy, theta l0), the norm of scaled_norm.
template <class Real>
double state_max_norm(const Body<Real>& body, const DofMap& dofs) {
  const auto& p = body.particles;
  double largest = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (dofs.at(q, 0) >= 0) largest = std::max(largest, std::abs(double(p.ux[q])));
    if (dofs.at(q, 1) >= 0) largest = std::max(largest, std::abs(double(p.uy[q])));
    if (dofs.at(q, 2) >= 0) largest = std::max(largest, std::abs(double(p.theta[q]) * body.spacing()));
  }
  return largest;
}

}  // namespace mpstopo
