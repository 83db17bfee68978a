#include "engine/solve/two_level_preconditioner.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

namespace mpstopo {

namespace {

// The diagonal blocks of the linear stiffness by probing (see the header), 9 per particle.
template <class Real>
std::vector<double> probed_diagonal_blocks(ForceOperator<Real>& work, const DofMap& dofs) {
  const Body<Real>& body = work.body();
  const auto& p = body.particles;
  const std::size_t n = body.size();
  const int m = 2 * body.stencil().reach() + 1;
  const auto colour = [m](int i, int j) { return ((j % m + m) % m) * m + ((i % m + m) % m); };
  std::vector<double> blocks(9 * n, 0.0);
  for (int c = 0; c < m * m; ++c)
    for (int dof = 0; dof < 3; ++dof) {
      for (std::size_t q = 0; q < n; ++q) {
        const bool on = colour(p.i[q], p.j[q]) == c && dofs.at(q, dof) >= 0;
        work.ux[q] = Real(on && dof == 0 ? 1 : 0);
        work.uy[q] = Real(on && dof == 1 ? 1 : 0);
        work.theta[q] = Real(on && dof == 2 ? 1 : 0);
      }
      work.evaluate(Kinematics::small, KernelPath::simd);
      for (std::size_t q = 0; q < n; ++q) {
        if (colour(p.i[q], p.j[q]) != c) continue;
        // Column dof of particle q's block: K e = -F(e).
        blocks[9 * q + std::size_t(dof)] = -double(work.fx[q]);
        blocks[9 * q + std::size_t(3 + dof)] = -double(work.fy[q]);
        blocks[9 * q + std::size_t(6 + dof)] = -double(work.torque[q]);
      }
    }
  return blocks;
}

}  // namespace

template <class Real>
std::vector<float> inverted_diagonal_blocks(ForceOperator<Real>& work, Kinematics kinematics,
                                            const DofMap& dofs, const kernels::StateView<Real>* state) {
  const Body<Real>& body = work.body();
  std::vector<float> out(9 * body.size(), 0.0f);
  const auto invert = [&](std::size_t q, const double* block) {
    Eigen::Matrix3d b = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(block);
    for (int d = 0; d < 3; ++d)
      if (dofs.at(q, d) < 0) b.row(d).setZero(), b.col(d).setZero(), b(d, d) = 1;
    Eigen::Matrix3d inv;
    bool invertible = false;
    b.computeInverseWithCheck(inv, invertible);
    if (!invertible) inv = b.diagonal().cwiseAbs().cwiseMax(1e-300).cwiseInverse().asDiagonal();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out[9 * q + std::size_t(3 * r + c)] = float(inv(r, c));
  };
  if (kinematics == Kinematics::small) {
    const std::vector<double> blocks = probed_diagonal_blocks(work, dofs);
    for (std::size_t q = 0; q < body.size(); ++q) invert(q, &blocks[9 * q]);
  } else {
    tangent_diagonal_blocks(body, kinematics, invert, state);
  }
  return out;
}

void apply_block_jacobi(const std::vector<float>& blocks, const DofMap& dofs, const Eigen::VectorXd& v,
                        Eigen::VectorXd& out) {
  out.resize(v.size());
  const std::size_t particles = dofs.equation.size() / 3;
  for (std::size_t q = 0; q < particles; ++q) {
    const float* inv = &blocks[9 * q];
    double in[3] = {0, 0, 0};
    for (int d = 0; d < 3; ++d)
      if (const int e = dofs.at(q, d); e >= 0) in[d] = v[e];
    for (int d = 0; d < 3; ++d)
      if (const int e = dofs.at(q, d); e >= 0)
        out[e] = inv[3 * d] * in[0] + inv[3 * d + 1] * in[1] + inv[3 * d + 2] * in[2];
  }
}

template <class Real>
bool TwoLevelPreconditioner::build(const Body<Real>& body, const DofMap& dofs, int block,
                                   std::vector<float> jacobi, const LinearOperator& stiffness, bool symmetric,
                                   const std::type_identity_t<kernels::StateView<Real>>* deformed) {
  dofs_ = &dofs;
  const std::size_t n = body.size();
  const auto& p = body.particles;
  // The rotation modes turn about the aggregates' centroids in the configuration K belongs to: a
  // rotation about reference arms is no rigid motion of a body that has turned.
  const auto x = [&](std::size_t q) { return body.x0(q) + (deformed ? double(deformed->ux[q]) : 0.0); };
  const auto y = [&](std::size_t q) { return body.y0(q) + (deformed ? double(deformed->uy[q]) : 0.0); };
  jacobi_ = std::move(jacobi);

  // Aggregates: B x B lattice cells, numbered by first appearance.
  std::map<std::pair<int, int>, int> number;
  aggregate_.resize(n);
  std::vector<std::pair<int, int>> where;  // aggregate -> (ai, aj)
  const auto floor_div = [block](int a) { return a >= 0 ? a / block : -((-a + block - 1) / block); };
  for (std::size_t q = 0; q < n; ++q) {
    const std::pair<int, int> key{floor_div(p.i[q]), floor_div(p.j[q])};
    auto [it, fresh] = number.try_emplace(key, int(where.size()));
    if (fresh) where.push_back(key);
    aggregate_[q] = it->second;
  }
  const std::size_t aggregates = where.size();
  std::vector<double> cx(aggregates, 0), cy(aggregates, 0), count(aggregates, 0);
  for (std::size_t q = 0; q < n; ++q) {
    cx[std::size_t(aggregate_[q])] += x(q);
    cy[std::size_t(aggregate_[q])] += y(q);
    count[std::size_t(aggregate_[q])] += 1;
  }
  arm_x_.resize(n);
  arm_y_.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = std::size_t(aggregate_[q]);
    arm_x_[q] = float(x(q) - cx[a] / count[a]);
    arm_y_[q] = float(y(q) - cy[a] / count[a]);
  }
  // The coarse dofs: mode m of aggregate a is 3 a + m. A mode that touches no free dof (an
  // aggregate inside a support) is still numbered; its row becomes identity below.
  coarse_dofs_ = int(3 * aggregates);
  // Mode values at a particle's dofs (x, y, theta) for modes tx, ty, and the rotation about the
  // centroid, (-(y - yc), x - xc, 1).
  const auto mode = [&](std::size_t q, int m, int dof) -> double {
    if (m == 0) return dof == 0 ? 1 : 0;
    if (m == 1) return dof == 1 ? 1 : 0;
    return dof == 0 ? -double(arm_y_[q]) : dof == 1 ? double(arm_x_[q]) : 1.0;
  };
  const auto colour = [&](std::size_t a) {
    const int ci = ((where[a].first % 3) + 3) % 3, cj = ((where[a].second % 3) + 3) % 3;
    return 3 * cj + ci;
  };
  std::vector<Eigen::Triplet<double>> entries;  // (row, column) of A_c
  Eigen::VectorXd v(dofs.count), kv;
  for (int c = 0; c < 9; ++c)
    for (int m = 0; m < 3; ++m) {
      // v = the mode m of every aggregate of colour c.
      v.setZero();
      for (std::size_t q = 0; q < n; ++q)
        if (colour(std::size_t(aggregate_[q])) == c)
          for (int dof = 0; dof < 3; ++dof)
            if (const int e = dofs.at(q, dof); e >= 0) v[e] = mode(q, m, dof);
      stiffness(v, kv);
      // Row (b, mode r) of A_c, column (a, m) with a the aggregate of colour c next to b.
      std::vector<double> row(3 * aggregates, 0.0);
      for (std::size_t q = 0; q < n; ++q) {
        const std::size_t b = std::size_t(aggregate_[q]);
        for (int r = 0; r < 3; ++r)
          for (int dof = 0; dof < 3; ++dof)
            if (const int e = dofs.at(q, dof); e >= 0) row[3 * b + std::size_t(r)] += mode(q, r, dof) * kv[e];
      }
      for (std::size_t b = 0; b < aggregates; ++b)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            // The aggregate of colour c next to b, if any (`number`: lattice block -> aggregate).
            const auto it = number.find({where[b].first + di, where[b].second + dj});
            if (it == number.end() || colour(std::size_t(it->second)) != c) continue;
            for (int r = 0; r < 3; ++r) {
              const double value = row[3 * b + std::size_t(r)];
              if (value != 0) entries.emplace_back(int(3 * b) + r, 3 * it->second + m, value);
            }
          }
    }
  // Coarse dofs with no free fine dof get an identity row, so that A_c stays regular.
  std::vector<bool> used(3 * aggregates, false);
  for (const auto& e : entries) used[std::size_t(e.row())] = true;
  for (std::size_t k = 0; k < used.size(); ++k)
    if (!used[k]) entries.emplace_back(int(k), int(k), 1.0);
  // Stored transposed, as the sparse solver takes it (engine/model/tangent.h).
  for (auto& e : entries) e = Eigen::Triplet<double>(e.col(), e.row(), e.value());
  SparseTransposed act(coarse_dofs_, coarse_dofs_);
  act.setFromTriplets(entries.begin(), entries.end());
  // Symmetric K: probing leaves round-off asymmetry, and the Cholesky factorisation reads one
  // triangle.
  return coarse_.factor(act, symmetric);
}

void TwoLevelPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  apply_block_jacobi(jacobi_, *dofs_, r, z);
  // The coarse correction P A_c^-1 P^T r.
  const std::size_t n = aggregate_.size();
  Eigen::VectorXd rc = Eigen::VectorXd::Zero(coarse_dofs_), zc;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = 3 * std::size_t(aggregate_[q]);
    const int ex = dofs_->at(q, 0), ey = dofs_->at(q, 1), et = dofs_->at(q, 2);
    const double x = ex >= 0 ? r[ex] : 0, y = ey >= 0 ? r[ey] : 0, t = et >= 0 ? r[et] : 0;
    rc[Eigen::Index(a)] += x;
    rc[Eigen::Index(a + 1)] += y;
    rc[Eigen::Index(a + 2)] += -double(arm_y_[q]) * x + double(arm_x_[q]) * y + t;
  }
  coarse_.solve(rc, zc);
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = 3 * std::size_t(aggregate_[q]);
    const int ex = dofs_->at(q, 0), ey = dofs_->at(q, 1), et = dofs_->at(q, 2);
    if (ex >= 0) z[ex] += zc[Eigen::Index(a)] - double(arm_y_[q]) * zc[Eigen::Index(a + 2)];
    if (ey >= 0) z[ey] += zc[Eigen::Index(a + 1)] + double(arm_x_[q]) * zc[Eigen::Index(a + 2)];
    if (et >= 0) z[et] += zc[Eigen::Index(a + 2)];
  }
}

template bool TwoLevelPreconditioner::build(const Body<float>&, const DofMap&, int, std::vector<float>,
                                            const LinearOperator&, bool, const kernels::StateView<float>*);
template bool TwoLevelPreconditioner::build(const Body<double>&, const DofMap&, int, std::vector<float>,
                                            const LinearOperator&, bool, const kernels::StateView<double>*);
template std::vector<float> inverted_diagonal_blocks(ForceOperator<float>&, Kinematics, const DofMap&,
                                                     const kernels::StateView<float>*);
template std::vector<float> inverted_diagonal_blocks(ForceOperator<double>&, Kinematics, const DofMap&,
                                                     const kernels::StateView<double>*);

}  // namespace mpstopo
