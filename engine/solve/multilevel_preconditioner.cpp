#include "engine/solve/multilevel_preconditioner.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "engine/model/force_evaluator.h"

namespace mpstopo {

namespace {

// The offsets between particles that K couples: two bonds or fewer apart, except 0.
std::vector<LatticeOffset> coupled_offsets(const LatticeStencil& stencil) {
  std::vector<LatticeOffset> coupled;
  for (int a = -1; a < stencil.size(); ++a)
    for (int b = -1; b < stencil.size(); ++b) {
      const LatticeOffset oa = a < 0 ? LatticeOffset{0, 0} : stencil.offset(a);
      const LatticeOffset ob = b < 0 ? LatticeOffset{0, 0} : stencil.offset(b);
      const LatticeOffset o{oa.di + ob.di, oa.dj + ob.dj};
      if ((o.di != 0 || o.dj != 0) &&
          std::none_of(coupled.begin(), coupled.end(),
                       [&](const LatticeOffset& c) { return c.di == o.di && c.dj == o.dj; }))
        coupled.push_back(o);
    }
  return coupled;
}

// The fewest colours (i + step j) mod count such that no two particles of a colour are coupled by
// K, that is two bonds or fewer apart: no offset o1 + o2 of two stencil offsets (or one) is a
// nonzero multiple of the colouring's lattice. For the bonds of radius 2 l0 it finds 17 colours
// ((4, 1) and (-1, 4) apart, 4.12 cells), where the square colouring (i mod 5, j mod 5) needs 25.
std::pair<int, int> probe_colouring(const LatticeStencil& stencil) {
  const std::vector<LatticeOffset> coupled = coupled_offsets(stencil);
  const int m = 2 * stencil.reach() + 1;  // the square colouring's period: always a fallback
  for (int count = 1; count < m * m; ++count)
    for (int step = 0; step < count; ++step) {
      const bool clash = std::any_of(coupled.begin(), coupled.end(), [&](const LatticeOffset& o) {
        return ((o.di + step * o.dj) % count + count) % count == 0;
      });
      if (!clash) return {count, step};
    }
  return {m * m, m};  // (i + m j) mod m^2 for |di|, |dj| < m: the square colouring
}

// The diagonal blocks of the linear stiffness by probing (see the header), handed to sink(q,
// block) colour by colour: a colour's 9 values a particle are all that is held at once.
template <class Real, class Sink>
void probed_diagonal_blocks(ForceOperator<Real>& work, const DofMap& dofs, Sink&& sink) {
  const Body<Real>& body = work.body();
  const auto& p = body.particles;
  const std::size_t n = body.size();
  const auto [colours, step] = probe_colouring(body.stencil());
  const auto colour = [colours = colours, step = step](int i, int j) {
    return ((i + step * j) % colours + colours) % colours;
  };
  std::vector<std::size_t> members;
  std::vector<double> blocks;
  for (int c = 0; c < colours; ++c) {
    members.clear();
    for (std::size_t q = 0; q < n; ++q)
      if (colour(p.i[q], p.j[q]) == c) members.push_back(q);
    blocks.assign(9 * members.size(), 0.0);
    for (int dof = 0; dof < 3; ++dof) {
      for (std::size_t q = 0; q < n; ++q) {
        const bool on = colour(p.i[q], p.j[q]) == c && dofs.at(q, dof) >= 0;
        work.ux[q] = Real(on && dof == 0 ? 1 : 0);
        work.uy[q] = Real(on && dof == 1 ? 1 : 0);
        work.theta[q] = Real(on && dof == 2 ? 1 : 0);
      }
      work.evaluate(Kinematics::small, KernelPath::simd);
      for (std::size_t k = 0; k < members.size(); ++k) {
        const std::size_t q = members[k];
        // Column dof of particle q's block: K e = -F(e).
        blocks[9 * k + std::size_t(dof)] = -double(work.fx[q]);
        blocks[9 * k + std::size_t(3 + dof)] = -double(work.fy[q]);
        blocks[9 * k + std::size_t(6 + dof)] = -double(work.torque[q]);
      }
    }
    for (std::size_t k = 0; k < members.size(); ++k) sink(members[k], &blocks[9 * k]);
  }
}

// The colours of the coarse matrix's probes: a product K v with v the modes of every aggregate of
// one colour gives the entries of A_c between those aggregates and each aggregate b that couples
// to one, as long as b couples to at most one of them. The aggregates that are the first part of
// their block take the colour of the block, (bi mod M, bj mod M) with blocks that couple at most D
// apart and M = 2 D + 1 (a 3 x 3 colouring for 4 x 4 blocks and bonds of 2 l0). The further parts
// of split blocks are coloured greedily, in order, with colours from M^2 up, each different from
// every further part within two couplings of it.
struct ProbeColours {
  int count = 0;
  std::vector<int> of;  // per aggregate
  // The aggregates each aggregate couples to, itself included: coupled[coupled_start[b] ..
  // coupled_start[b + 1]], ascending.
  std::vector<std::uint32_t> coupled_start, coupled;
};

template <class Real>
ProbeColours probe_colours(const Body<Real>& body, int block, const std::vector<std::int32_t>& aggregate,
                           const AggregateNodes& nodes, const std::vector<std::uint32_t>& member_start,
                           const std::vector<std::uint32_t>& members) {
  const auto& p = body.particles;
  const std::size_t aggregates = nodes.size();
  const std::vector<LatticeOffset> offsets = coupled_offsets(body.stencil());
  int extent = 0;
  for (const LatticeOffset& o : offsets) extent = std::max({extent, std::abs(o.di), std::abs(o.dj)});
  std::vector<std::vector<std::uint32_t>> lists(aggregates);
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      auto& list = lists[b];
      list.push_back(std::uint32_t(b));
      for (std::uint32_t k = member_start[b]; k < member_start[b + 1]; ++k) {
        const std::size_t q = members[k];
        for (const LatticeOffset& o : offsets)
          if (const std::int32_t r = body.index.find(p.i[q] + o.di, p.j[q] + o.dj);
              r >= 0 && aggregate[std::size_t(r)] != std::int32_t(b))
            list.push_back(std::uint32_t(aggregate[std::size_t(r)]));
      }
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
  });
  ProbeColours c;
  c.coupled_start.assign(aggregates + 1, 0);
  for (std::size_t b = 0; b < aggregates; ++b)
    c.coupled_start[b + 1] = c.coupled_start[b] + std::uint32_t(lists[b].size());
  c.coupled.reserve(c.coupled_start.back());
  for (auto& list : lists) {
    c.coupled.insert(c.coupled.end(), list.begin(), list.end());
    std::vector<std::uint32_t>().swap(list);
  }
  const int reach = (extent + block - 1) / block, m = 2 * reach + 1;
  c.of.assign(aggregates, -1);
  c.count = 0;
  for (std::size_t a = 0; a < aggregates; ++a)
    if (nodes.part[a] == 0) {
      c.of[a] = m * (((nodes.j[a] % m) + m) % m) + (((nodes.i[a] % m) + m) % m);
      c.count = std::max(c.count, c.of[a] + 1);
    }
  std::vector<int> taken;
  for (std::size_t a = 0; a < aggregates; ++a) {
    if (nodes.part[a] == 0) continue;
    taken.clear();
    for (std::uint32_t e = c.coupled_start[a]; e < c.coupled_start[a + 1]; ++e) {
      const std::uint32_t b = c.coupled[e];
      for (std::uint32_t f = c.coupled_start[b]; f < c.coupled_start[b + 1]; ++f)
        if (const int colour = c.of[c.coupled[f]]; colour >= m * m) taken.push_back(colour);
    }
    int colour = m * m;
    while (std::find(taken.begin(), taken.end(), colour) != taken.end()) ++colour;
    c.of[a] = colour;
    c.count = std::max(c.count, colour + 1);
  }
  return c;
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
    probed_diagonal_blocks(work, dofs, invert);
  } else {
    tangent_diagonal_blocks(body, kinematics, invert, state);
  }
  return out;
}

void apply_block_jacobi(const std::vector<float>& blocks, const DofMap& dofs, const Eigen::VectorXd& v,
                        Eigen::VectorXd& out) {
  out.resize(v.size());
  for_each_chunk(dofs.equation.size() / 3, [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const float* inv = &blocks[9 * q];
      double in[3] = {0, 0, 0};
      for (int d = 0; d < 3; ++d)
        if (const int e = dofs.at(q, d); e >= 0) in[d] = v[e];
      for (int d = 0; d < 3; ++d)
        if (const int e = dofs.at(q, d); e >= 0)
          out[e] = inv[3 * d] * in[0] + inv[3 * d + 1] * in[1] + inv[3 * d + 2] * in[2];
    }
  });
}

template <class Real>
bool MultilevelPreconditioner::build(const Body<Real>& body, const DofMap& dofs, int block,
                                     std::vector<float> jacobi, const LinearOperator& stiffness,
                                     bool symmetric,
                                     const std::type_identity_t<kernels::StateView<Real>>* deformed,
                                     const HierarchySettings& hierarchy) {
  dofs_ = &dofs;
  const std::size_t n = body.size();
  const auto& p = body.particles;
  // The rotation modes turn about the aggregates' centroids in the configuration K belongs to: a
  // rotation about reference arms is no rigid motion of a body that has turned.
  const auto x = [&](std::size_t q) { return body.x0(q) + (deformed ? double(deformed->ux[q]) : 0.0); };
  const auto y = [&](std::size_t q) { return body.y0(q) + (deformed ? double(deformed->uy[q]) : 0.0); };
  jacobi_ = std::move(jacobi);

  // Aggregates: B x B lattice cells split into the parts joined through faces, numbered by first
  // appearance, at their particles' centroids (engine/solve/lattice_aggregates.h).
  constexpr int faces[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  LatticeAggregates lattice = group_into_aggregates(
      n, block, [&](std::size_t q) { return LatticePoint{p.i[q], p.j[q], x(q), y(q), 1.0, true}; },
      [&](std::size_t q, auto&& joined) {
        for (const auto& f : faces)
          if (const std::int32_t r = body.index.find(p.i[q] + f[0], p.j[q] + f[1]); r >= 0)
            joined(std::size_t(r));
      });
  aggregate_ = std::move(lattice.aggregate_of);
  AggregateNodes& nodes = lattice.nodes;
  const std::size_t aggregates = nodes.size();
  // Each aggregate's particles in ascending order, for the restriction.
  member_start_.assign(aggregates + 1, 0);
  for (std::size_t q = 0; q < n; ++q) ++member_start_[std::size_t(aggregate_[q]) + 1];
  for (std::size_t a = 0; a < aggregates; ++a) member_start_[a + 1] += member_start_[a];
  members_.resize(n);
  {
    std::vector<std::uint32_t> next(member_start_.begin(), member_start_.end() - 1);
    for (std::size_t q = 0; q < n; ++q) members_[next[std::size_t(aggregate_[q])]++] = std::uint32_t(q);
  }
  arm_x_.resize(n);
  arm_y_.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = std::size_t(aggregate_[q]);
    arm_x_[q] = float(x(q) - nodes.x[a]);
    arm_y_[q] = float(y(q) - nodes.y[a]);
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
  const ProbeColours colours = probe_colours(body, block, aggregate_, nodes, member_start_, members_);
  // The 3 x 3 blocks of A_c between each aggregate b and the aggregates it couples to (itself
  // among them): blocks[9 e + 3 r + m] = A_c(3 b + r, 3 a + m) for a = colours.coupled[e].
  std::vector<double> blocks(9 * colours.coupled.size(), 0.0);
  std::vector<double> row(3 * aggregates);
  Eigen::VectorXd v(dofs.count), kv;
  for (int c = 0; c < colours.count; ++c)
    for (int m = 0; m < 3; ++m) {
      // v = the mode m of every aggregate of colour c.
      v.setZero();
      for (std::size_t q = 0; q < n; ++q)
        if (colours.of[std::size_t(aggregate_[q])] == c)
          for (int dof = 0; dof < 3; ++dof)
            if (const int e = dofs.at(q, dof); e >= 0) v[e] = mode(q, m, dof);
      stiffness(v, kv);
      // Row (b, mode r) of A_c, column (a, m) with a the aggregate of colour c that b couples to.
      std::fill(row.begin(), row.end(), 0.0);
      for (std::size_t q = 0; q < n; ++q) {
        const std::size_t b = std::size_t(aggregate_[q]);
        for (int r = 0; r < 3; ++r)
          for (int dof = 0; dof < 3; ++dof)
            if (const int e = dofs.at(q, dof); e >= 0) row[3 * b + std::size_t(r)] += mode(q, r, dof) * kv[e];
      }
      for (std::size_t b = 0; b < aggregates; ++b)
        for (std::uint32_t e = colours.coupled_start[b]; e < colours.coupled_start[b + 1]; ++e) {
          if (colours.of[colours.coupled[e]] != c) continue;
          for (int r = 0; r < 3; ++r) blocks[9 * e + std::size_t(3 * r + m)] = row[3 * b + std::size_t(r)];
        }
    }
  std::vector<double>().swap(row);
  RowMatrix act(coarse_dofs_, coarse_dofs_);
  {
    Eigen::VectorXi per_row(coarse_dofs_);
    for (std::size_t b = 0; b < aggregates; ++b)
      per_row.segment(Eigen::Index(3 * b), 3)
          .setConstant(int(3 * (colours.coupled_start[b + 1] - colours.coupled_start[b])));
    act.reserve(per_row);
  }
  for (std::size_t b = 0; b < aggregates; ++b)
    for (int r = 0; r < 3; ++r) {
      const int coarse_row = int(3 * b) + r;
      bool used = false;
      for (std::uint32_t e = colours.coupled_start[b]; e < colours.coupled_start[b + 1]; ++e)
        for (int m = 0; m < 3; ++m)
          if (const double value = blocks[9 * e + std::size_t(3 * r + m)]; value != 0) {
            act.insert(coarse_row, int(3 * colours.coupled[e]) + m) = value;
            used = true;
          }
      // Coarse dofs with no free fine dof get an identity row, so that A_c stays regular.
      if (!used) act.insert(coarse_row, coarse_row) = 1.0;
    }
  std::vector<double>().swap(blocks);
  act.makeCompressed();
  // Symmetric K: probing leaves round-off asymmetry, and the Cholesky factorisation reads one
  // triangle.
  return coarse_.build(std::move(act), std::move(nodes), symmetric, hierarchy);
}

void MultilevelPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  apply_block_jacobi(jacobi_, *dofs_, r, z);
  // The coarse correction P B_c P^T r. P^T r aggregate by aggregate, each over its particles in
  // ascending order: the sums of a serial loop over the particles, in parallel.
  const std::size_t aggregates = member_start_.size() - 1;
  Eigen::VectorXd rc(coarse_dofs_), zc;
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      double sx = 0, sy = 0, st = 0;
      for (std::size_t k = member_start_[a]; k < member_start_[a + 1]; ++k) {
        const std::size_t q = members_[k];
        const int ex = dofs_->at(q, 0), ey = dofs_->at(q, 1), et = dofs_->at(q, 2);
        const double x = ex >= 0 ? r[ex] : 0, y = ey >= 0 ? r[ey] : 0, t = et >= 0 ? r[et] : 0;
        sx += x;
        sy += y;
        st += -double(arm_y_[q]) * x + double(arm_x_[q]) * y + t;
      }
      rc[Eigen::Index(3 * a)] = sx;
      rc[Eigen::Index(3 * a + 1)] = sy;
      rc[Eigen::Index(3 * a + 2)] = st;
    }
  });
  coarse_.apply(rc, zc);
  for_each_chunk(aggregate_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const std::size_t a = 3 * std::size_t(aggregate_[q]);
      const int ex = dofs_->at(q, 0), ey = dofs_->at(q, 1), et = dofs_->at(q, 2);
      if (ex >= 0) z[ex] += zc[Eigen::Index(a)] - double(arm_y_[q]) * zc[Eigen::Index(a + 2)];
      if (ey >= 0) z[ey] += zc[Eigen::Index(a + 1)] + double(arm_x_[q]) * zc[Eigen::Index(a + 2)];
      if (et >= 0) z[et] += zc[Eigen::Index(a + 2)];
    }
  });
}

template bool MultilevelPreconditioner::build(const Body<float>&, const DofMap&, int, std::vector<float>,
                                              const LinearOperator&, bool, const kernels::StateView<float>*,
                                              const HierarchySettings&);
template bool MultilevelPreconditioner::build(const Body<double>&, const DofMap&, int, std::vector<float>,
                                              const LinearOperator&, bool, const kernels::StateView<double>*,
                                              const HierarchySettings&);
template std::vector<float> inverted_diagonal_blocks(ForceOperator<float>&, Kinematics, const DofMap&,
                                                     const kernels::StateView<float>*);
template std::vector<float> inverted_diagonal_blocks(ForceOperator<double>&, Kinematics, const DofMap&,
                                                     const kernels::StateView<double>*);

}  // namespace mpstopo
