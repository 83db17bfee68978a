#include "engine/solve/multilevel_preconditioner.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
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
ProbeColours probe_colours(const Body<Real, 2>& body, int block, const std::vector<std::int32_t>& aggregate,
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

// The linear model's stiffness, written out bond by bond (docs/MODEL.md section 2, small
// kinematics). For bond i -> j of slot k, r = r0_ij, c = 1 / |r0|^2:
//   u_ij = (u_j - u_i) + thetabar (r_y, -r_x),   F_i += kd u_ij + (sig_m_i + sig_m_j) hw c r,
//   tau_i += kd (r x u_ij) / 2,                  sig_m_i = sum_k sw c r . (u_j - u_i),
// with kd = g K_dev, sw and hw the slot's strain and hydrostatic weights. K = -dF/dq is
//   K_dev = sum over bonds of kd C^T C, C = du_ij/d(q_i, q_j) = [-I, h | I, h], h = (r_y, -r_x) / 2,
//   K_hyd (the rows of particle i) = -sum_k hw c r_k (grad sig_m_i + grad sig_m_j)^T,
// where grad sig_m_i is -a_i at u_i, a_i = sum_k sw c r_k, and sw c r_k at u_j.
template <class Real>
struct LinearBond {
  double rx, ry, kd, hydro, strain;  // r0, g K_dev, hw / |r0|^2, sw / |r0|^2
};

template <class Real>
LinearBond<Real> linear_bond(const Body<Real, 2>& body, int k, std::size_t i) {
  const auto& c = body.slots()[std::size_t(k)];
  const double inv2 = double(c.inv_len0_2);
  return {double(c.r0x), double(c.r0y),
          double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * double(c.dev_stiffness),
          double(c.hydro_weight) * inv2, double(c.strain_weight) * inv2};
}

// The 3 x 3 diagonal blocks of the linear stiffness (rows and columns x, y, theta), without a
// product: the block of particle i is its bonds' kd C_i^T C_i and, of the hydrostatic part, its
// own sig_m's and its neighbours' dependence on u_i (every term of K_ii; the probes of an earlier
// version took 51 force evaluations for what is one pass over the bonds).
template <class Real, class Sink>
void linear_diagonal_blocks(const Body<Real, 2>& body, Sink&& sink) {
  const auto& bonds = body.bonds;
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      double a[2] = {0, 0};  // sum_k sw c r_k: -d sig_m_i / d u_i
      for (int k = 0; k < bonds.slots; ++k) {
        if (!bonds.has(k, i)) continue;
        const LinearBond<Real> b = linear_bond(body, k, i);
        a[0] += b.strain * b.rx, a[1] += b.strain * b.ry;
      }
      double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (int k = 0; k < bonds.slots; ++k) {
        if (!bonds.has(k, i)) continue;
        const LinearBond<Real> b = linear_bond(body, k, i);
        // kd C_i^T C_i, C_i = [[-1, 0, r_y / 2], [0, -1, -r_x / 2]].
        m[0] += b.kd, m[4] += b.kd;
        m[2] -= 0.5 * b.kd * b.ry, m[6] -= 0.5 * b.kd * b.ry;
        m[5] += 0.5 * b.kd * b.rx, m[7] += 0.5 * b.kd * b.rx;
        m[8] += 0.25 * b.kd * (b.rx * b.rx + b.ry * b.ry);
        // hw c r_k (a_i + sw c r_k)^T: the force of bond k on i through sig_m_i and sig_m_j.
        const double gx = a[0] + b.strain * b.rx, gy = a[1] + b.strain * b.ry;
        m[0] += b.hydro * b.rx * gx, m[1] += b.hydro * b.rx * gy;
        m[3] += b.hydro * b.ry * gx, m[4] += b.hydro * b.ry * gy;
      }
      sink(i, m);
    }
  });
}

// One aggregate's rows of a coarse matrix: a 3 x 3 block, [3 r + m], for each aggregate it
// couples to.
struct CoarseRow {
  std::vector<std::uint32_t> column;
  std::vector<std::array<double, 9>> block;
  std::array<double, 9>& at(std::uint32_t a) {
    for (std::size_t e = 0; e < column.size(); ++e)
      if (column[e] == a) return block[e];
    column.push_back(a);
    block.push_back({});
    return block.back();
  }
};

// A = P^T K P of the linear stiffness, with P the rigid modes of the aggregates, bond by bond from
// the expressions of linear_diagonal_blocks' comment, without a product of K: each aggregate's rows
// from its own particles' bonds, kd (C P)^T (C P), and from the hydrostatic part. hw / sw is the
// same for every slot (V / lambda), so that the hydrostatic forces derive from
// (hw / sw) sum_p sig_m_p^2 / 2 and K_hyd = sum_p h_p s_p^T, with s_p = grad sig_m_p and h_p the
// same sum with hw in place of sw: every particle p whose bonds reach the aggregate adds
// (P_a^T h_p) (P^T s_p)^T to its rows. In parallel by aggregate, every sum in the order of the
// aggregate's particles (and of the stars, ascending) and their slots. mode(q, m, d) is P's entry
// at particle q's dof d for mode m of q's aggregate (0 at a fixed dof).
// P's three rows at a particle (its x, y and rotation dofs) over its aggregate's modes: a
// translation x, a translation y and the rotation about the centroid, (-(y - yc), x - xc, 1); 0 at
// a fixed dof.
struct ModeRows {
  double x[3], y[3], t[3];
  ModeRows(const DofMap<2>& dofs, std::size_t q, double arm_x, double arm_y) {
    const double fx = dofs.at(q, 0) >= 0, fy = dofs.at(q, 1) >= 0, ft = dofs.at(q, 2) >= 0;
    x[0] = fx, x[1] = 0, x[2] = -arm_y * fx;
    y[0] = 0, y[1] = fy, y[2] = arm_x * fy;
    t[0] = 0, t[1] = 0, t[2] = ft;
  }
};

template <class Real>
std::vector<CoarseRow> linear_coarse_rows(const Body<Real, 2>& body, const DofMap<2>& dofs,
                                          const std::vector<std::int32_t>& aggregate,
                                          const std::vector<std::uint32_t>& member_start,
                                          const std::vector<std::uint32_t>& members,
                                          const std::vector<float>& arm_x, const std::vector<float>& arm_y) {
  const auto& bonds = body.bonds;
  const std::size_t aggregates = member_start.size() - 1;
  std::vector<CoarseRow> rows(aggregates);
  const auto rows_of = [&](std::size_t q) { return ModeRows(dofs, q, double(arm_x[q]), double(arm_y[q])); };
  // P^T of a force on one particle: t[m] = the mode m's displacement at particle q, along v.
  const auto along = [&](const ModeRows& pq, double vx, double vy, double* t) {
    for (int m = 0; m < 3; ++m) t[m] = pq.x[m] * vx + pq.y[m] * vy;
  };
  struct StarEntry {
    std::uint32_t aggregate;
    double h[3], s[3];
  };
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> stars;
    std::vector<StarEntry> star;
    for (std::size_t a = begin; a < end; ++a) {
      CoarseRow& row = rows[a];
      row.at(std::uint32_t(a));  // the diagonal block first
      stars.clear();
      for (std::uint32_t e = member_start[a]; e < member_start[a + 1]; ++e) {
        const std::size_t i = members[e];
        const ModeRows pi = rows_of(i);
        stars.push_back(std::uint32_t(i));
        for (int k = 0; k < bonds.slots; ++k) {
          if (!bonds.has(k, i)) continue;
          const LinearBond<Real> b = linear_bond(body, k, i);
          const std::size_t j = std::size_t(bonds.at(k, i));
          const ModeRows pj = rows_of(j);
          stars.push_back(std::uint32_t(j));
          const std::uint32_t aj = std::uint32_t(aggregate[j]);
          // W = C P over the two particles: W_i = C_i P_i, W_j = C_j P_j (2 x 3 each).
          double wi[2][3], wj[2][3];
          for (int m = 0; m < 3; ++m) {
            wi[0][m] = -pi.x[m] + 0.5 * b.ry * pi.t[m];
            wi[1][m] = -pi.y[m] - 0.5 * b.rx * pi.t[m];
            wj[0][m] = pj.x[m] + 0.5 * b.ry * pj.t[m];
            wj[1][m] = pj.y[m] - 0.5 * b.rx * pj.t[m];
          }
          if (aj == a) {
            if (j > i) {  // inside the aggregate: the bond once, from its lower end
              std::array<double, 9>& block = row.at(aj);
              for (int r = 0; r < 3; ++r)
                for (int m = 0; m < 3; ++m)
                  block[std::size_t(3 * r + m)] += b.kd * ((wi[0][r] + wj[0][r]) * (wi[0][m] + wj[0][m]) +
                                                           (wi[1][r] + wj[1][r]) * (wi[1][m] + wj[1][m]));
            }
          } else {
            std::array<double, 9>& own = row.at(std::uint32_t(a));
            for (int r = 0; r < 3; ++r)
              for (int m = 0; m < 3; ++m)
                own[std::size_t(3 * r + m)] += b.kd * (wi[0][r] * wi[0][m] + wi[1][r] * wi[1][m]);
            std::array<double, 9>& other = row.at(aj);
            for (int r = 0; r < 3; ++r)
              for (int m = 0; m < 3; ++m)
                other[std::size_t(3 * r + m)] += b.kd * (wi[0][r] * wj[0][m] + wi[1][r] * wj[1][m]);
          }
        }
      }
      // The stars that reach the aggregate: its particles and their neighbours, each once.
      std::sort(stars.begin(), stars.end());
      stars.erase(std::unique(stars.begin(), stars.end()), stars.end());
      for (const std::uint32_t sp : stars) {
        const std::size_t p = sp;
        // P^T h_p and P^T s_p, aggregate by aggregate.
        star.clear();
        const auto add = [&](std::size_t q, double hx, double hy, double sx, double sy) {
          const std::uint32_t g = std::uint32_t(aggregate[q]);
          StarEntry* entry = nullptr;
          for (StarEntry& x : star)
            if (x.aggregate == g) entry = &x;
          if (!entry) star.push_back({g, {0, 0, 0}, {0, 0, 0}}), entry = &star.back();
          double th[3], ts[3];
          const ModeRows pq = rows_of(q);
          along(pq, hx, hy, th);
          along(pq, sx, sy, ts);
          for (int m = 0; m < 3; ++m) entry->h[m] += th[m], entry->s[m] += ts[m];
        };
        double hx = 0, hy = 0, sx = 0, sy = 0;
        for (int k = 0; k < bonds.slots; ++k) {
          if (!bonds.has(k, p)) continue;
          const LinearBond<Real> b = linear_bond(body, k, p);
          add(std::size_t(bonds.at(k, p)), b.hydro * b.rx, b.hydro * b.ry, b.strain * b.rx, b.strain * b.ry);
          hx += b.hydro * b.rx, hy += b.hydro * b.ry, sx += b.strain * b.rx, sy += b.strain * b.ry;
        }
        add(p, -hx, -hy, -sx, -sy);
        const StarEntry* own = nullptr;
        for (const StarEntry& x : star)
          if (x.aggregate == std::uint32_t(a)) own = &x;
        if (!own) continue;  // the star reaches the aggregate's particles only through their bonds
        for (const StarEntry& x : star) {
          std::array<double, 9>& block = row.at(x.aggregate);
          for (int r = 0; r < 3; ++r)
            for (int m = 0; m < 3; ++m) block[std::size_t(3 * r + m)] += own->h[r] * x.s[m];
        }
      }
    }
  });
  return rows;
}

// A = P^T K P by probing K's products (the header): the coarse rows of every aggregate.
template <class Real, class Mode>
std::vector<CoarseRow> probed_coarse_rows(const Body<Real, 2>& body, const DofMap<2>& dofs, int block,
                                          const std::vector<std::int32_t>& aggregate,
                                          const AggregateNodes& nodes,
                                          const std::vector<std::uint32_t>& member_start,
                                          const std::vector<std::uint32_t>& members, Mode&& mode,
                                          const LinearOperator& stiffness) {
  const std::size_t n = body.size(), aggregates = nodes.size();
  const ProbeColours colours = probe_colours(body, block, aggregate, nodes, member_start, members);
  std::vector<CoarseRow> rows(aggregates);
  for (std::size_t b = 0; b < aggregates; ++b)
    for (std::uint32_t e = colours.coupled_start[b]; e < colours.coupled_start[b + 1]; ++e)
      rows[b].at(colours.coupled[e]);
  std::vector<double> row(3 * aggregates);
  Eigen::VectorXd v(dofs.count), kv;
  for (int c = 0; c < colours.count; ++c)
    for (int m = 0; m < 3; ++m) {
      // v = the mode m of every aggregate of colour c.
      v.setZero();
      for (std::size_t q = 0; q < n; ++q)
        if (colours.of[std::size_t(aggregate[q])] == c)
          for (int dof = 0; dof < 3; ++dof)
            if (const int e = dofs.at(q, dof); e >= 0) v[e] = mode(q, m, dof);
      stiffness(v, kv);
      // Row (b, mode r) of A_c, column (a, m) with a the aggregate of colour c that b couples to.
      std::fill(row.begin(), row.end(), 0.0);
      for (std::size_t q = 0; q < n; ++q) {
        const std::size_t b = std::size_t(aggregate[q]);
        for (int r = 0; r < 3; ++r)
          for (int dof = 0; dof < 3; ++dof)
            if (const int e = dofs.at(q, dof); e >= 0) row[3 * b + std::size_t(r)] += mode(q, r, dof) * kv[e];
      }
      for (std::size_t b = 0; b < aggregates; ++b)
        for (std::size_t e = 0; e < rows[b].column.size(); ++e) {
          if (colours.of[rows[b].column[e]] != c) continue;
          for (int r = 0; r < 3; ++r) rows[b].block[e][std::size_t(3 * r + m)] = row[3 * b + std::size_t(r)];
        }
    }
  return rows;
}

}  // namespace

template <class Real>
std::vector<float> inverted_diagonal_blocks(ForceOperator<Real, 2>& work, Kinematics kinematics,
                                            const DofMap<2>& dofs, const kernels::StateView<Real>* state) {
  const Body<Real, 2>& body = work.body();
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
    linear_diagonal_blocks(body, invert);
  } else {
    tangent_diagonal_blocks(body, kinematics, invert, state);
  }
  return out;
}

void apply_block_jacobi(const std::vector<float>& blocks, const DofMap<2>& dofs, const Eigen::VectorXd& v,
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
bool MultilevelPreconditioner::build(const Body<Real, 2>& body, const DofMap<2>& dofs, int block,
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
  // P's entries: the mode values at free dofs.
  const auto free_mode = [&](std::size_t q, int m, int dof) {
    return dofs.at(q, dof) >= 0 ? mode(q, m, dof) : 0.0;
  };
  // A_c of the linear stiffness bond by bond; of any other K (the tangent at a Newton iterate), by
  // probing its products.
  std::vector<CoarseRow> rows =
      symmetric && !deformed
          ? linear_coarse_rows(body, dofs, aggregate_, member_start_, members_, arm_x_, arm_y_)
          : probed_coarse_rows(body, dofs, block, aggregate_, nodes, member_start_, members_, free_mode,
                               stiffness);
  // A_c in compressed row storage at once, row by row: the blocks of each row's aggregates in
  // column order, its nonzeros only (a coarse dof with no free fine dof gets an identity row, so
  // that A_c stays regular). Counted first, so that the storage is allocated once at its size
  // (inserting into reserved rows, then compressing, held two copies at the peak).
  std::vector<std::vector<std::size_t>> order(aggregates);
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      order[b].resize(rows[b].column.size());
      for (std::size_t e = 0; e < order[b].size(); ++e) order[b][e] = e;
      std::sort(order[b].begin(), order[b].end(),
                [&](std::size_t e1, std::size_t e2) { return rows[b].column[e1] < rows[b].column[e2]; });
    }
  });
  const auto row_entries = [&](std::size_t b, int r, auto&& f) {
    bool used = false;
    for (const std::size_t e : order[b])
      for (int m = 0; m < 3; ++m)
        if (const double value = rows[b].block[e][std::size_t(3 * r + m)]; value != 0)
          f(int(3 * rows[b].column[e]) + m, value), used = true;
    if (!used) f(int(3 * b) + r, 1.0);
  };
  RowMatrix act(coarse_dofs_, coarse_dofs_);
  {
    std::vector<int> start(std::size_t(coarse_dofs_) + 1, 0);
    for (std::size_t b = 0; b < aggregates; ++b)
      for (int r = 0; r < 3; ++r) {
        int count = 0;
        row_entries(b, r, [&](int, double) { ++count; });
        start[3 * b + std::size_t(r) + 1] = count;
      }
    for (std::size_t k = 0; k + 1 < start.size(); ++k) start[k + 1] += start[k];
    act.resizeNonZeros(start.back());
    std::copy(start.begin(), start.end(), act.outerIndexPtr());
    for (std::size_t b = 0; b < aggregates; ++b)
      for (int r = 0; r < 3; ++r) {
        int at = start[3 * b + std::size_t(r)];
        row_entries(b, r, [&](int column, double value) {
          act.innerIndexPtr()[at] = column;
          act.valuePtr()[at] = value;
          ++at;
        });
      }
  }
  std::vector<CoarseRow>().swap(rows);
  std::vector<std::vector<std::size_t>>().swap(order);
  act.makeCompressed();
  // Symmetric K: either way A_c is symmetric to round-off, and the Cholesky factorisation reads
  // one triangle.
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

template bool MultilevelPreconditioner::build(const Body<float, 2>&, const DofMap<2>&, int,
                                              std::vector<float>, const LinearOperator&, bool,
                                              const kernels::StateView<float>*, const HierarchySettings&);
template bool MultilevelPreconditioner::build(const Body<double, 2>&, const DofMap<2>&, int,
                                              std::vector<float>, const LinearOperator&, bool,
                                              const kernels::StateView<double>*, const HierarchySettings&);
template std::vector<float> inverted_diagonal_blocks(ForceOperator<float, 2>&, Kinematics, const DofMap<2>&,
                                                     const kernels::StateView<float>*);
template std::vector<float> inverted_diagonal_blocks(ForceOperator<double, 2>&, Kinematics, const DofMap<2>&,
                                                     const kernels::StateView<double>*);

}  // namespace mpstopo
