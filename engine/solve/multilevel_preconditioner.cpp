#include "engine/solve/multilevel_preconditioner.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/model/force_evaluator.h"
#include "engine/model/tangent.h"

namespace mpstopo {

namespace {

// The rigid modes of an aggregate at one of its particles, whose arm from the centroid is a.
template <int Dimension>
struct RigidModes;

// Translations x and y, and the rotation about the centroid, (-(y - yc), x - xc, 1).
template <>
struct RigidModes<2> {
  static constexpr int count = 3;
  static void mode(int m, const float* a, double t[3]) {
    t[0] = m == 0 ? 1.0 : m == 2 ? -double(a[1]) : 0.0;
    t[1] = m == 1 ? 1.0 : m == 2 ? double(a[0]) : 0.0;
    t[2] = m == 2 ? 1.0 : 0.0;
  }
  // sum += P^T v at the particle (v its unknowns, 0 at fixed ones).
  static void restrict_add(const float* a, const double v[3], double sum[3]) {
    sum[0] += v[0];
    sum[1] += v[1];
    sum[2] += -double(a[1]) * v[0] + double(a[0]) * v[1] + v[2];
  }
  // u = P c at the particle.
  static void prolong(const float* a, const double c[3], double u[3]) {
    u[0] = c[0] - double(a[1]) * c[2];
    u[1] = c[1] + double(a[0]) * c[2];
    u[2] = c[2];
  }
};

// Translations m = 0, 1, 2; rotations about x, y, z for m = 3, 4, 5 (u = e x a, theta = e).
template <>
struct RigidModes<3> {
  static constexpr int count = 6;
  static void mode(int m, const float* a, double t[6]) {
    std::fill(t, t + 6, 0.0);
    if (m < 3) {
      t[m] = 1;
      return;
    }
    const int axis = m - 3;
    const double e[3] = {axis == 0 ? 1.0 : 0.0, axis == 1 ? 1.0 : 0.0, axis == 2 ? 1.0 : 0.0};
    t[0] = e[1] * a[2] - e[2] * a[1];
    t[1] = e[2] * a[0] - e[0] * a[2];
    t[2] = e[0] * a[1] - e[1] * a[0];
    t[3 + axis] = 1;
  }
  static void restrict_add(const float* a, const double v[6], double sum[6]) {
    for (int m = 0; m < 6; ++m) {
      double t[6];
      mode(m, a, t);
      for (int d = 0; d < 6; ++d) sum[m] += t[d] * v[d];
    }
  }
  static void prolong(const float* a, const double c[6], double u[6]) {
    std::fill(u, u + 6, 0.0);
    for (int m = 0; m < 6; ++m) {
      double t[6];
      mode(m, a, t);
      for (int d = 0; d < 6; ++d) u[d] += t[d] * c[m];
    }
  }
};

// The offsets between particles that K couples: two bonds or fewer apart, except 0.
std::vector<LatticeOffset> coupled_offsets(const LatticeStencil& stencil) {
  std::vector<LatticeOffset> coupled;
  const auto same = [](const LatticeOffset& a, const LatticeOffset& b) {
    return a.di == b.di && a.dj == b.dj && a.dk == b.dk;
  };
  for (int a = -1; a < stencil.size(); ++a)
    for (int b = -1; b < stencil.size(); ++b) {
      const LatticeOffset oa = a < 0 ? LatticeOffset{} : stencil.offset(a);
      const LatticeOffset ob = b < 0 ? LatticeOffset{} : stencil.offset(b);
      const LatticeOffset o{oa.di + ob.di, oa.dj + ob.dj, oa.dk + ob.dk};
      if ((o.di != 0 || o.dj != 0 || o.dk != 0) &&
          std::none_of(coupled.begin(), coupled.end(), [&](const LatticeOffset& c) { return same(c, o); }))
        coupled.push_back(o);
    }
  return coupled;
}

template <class Real, int Dimension>
std::int32_t find_cell(const Body<Real, Dimension>& body, std::size_t q, const LatticeOffset& o) {
  const auto& p = body.particles;
  if constexpr (Dimension == 3)
    return body.index.find(p.i[q] + o.di, p.j[q] + o.dj, p.k[q] + o.dk);
  else
    return body.index.find(p.i[q] + o.di, p.j[q] + o.dj);
}

// One aggregate's rows of a coarse matrix: a block of modes x modes, [modes r + m], for each
// aggregate it couples to.
template <int Modes>
struct CoarseRow {
  std::vector<std::uint32_t> column;
  std::vector<std::array<double, Modes * Modes>> block;
  // The entry of aggregate a, added if new.
  std::size_t entry(std::uint32_t a) {
    for (std::size_t e = 0; e < column.size(); ++e)
      if (column[e] == a) return e;
    column.push_back(a);
    block.push_back({});
    return column.size() - 1;
  }
  std::array<double, Modes * Modes>& at(std::uint32_t a) { return block[entry(a)]; }
};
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
std::vector<CoarseRow<3>> linear_coarse_rows(const Body<Real, 2>& body, const DofMap<2>& dofs,
                                             const std::vector<std::int32_t>& aggregate,
                                             const std::vector<std::uint32_t>& member_start,
                                             const std::vector<std::uint32_t>& members,
                                             const std::vector<float>& arm) {
  const auto& bonds = body.bonds;
  const std::size_t aggregates = member_start.size() - 1;
  std::vector<CoarseRow<3>> rows(aggregates);
  const auto rows_of = [&](std::size_t q) {
    return ModeRows(dofs, q, double(arm[2 * q]), double(arm[2 * q + 1]));
  };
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
      CoarseRow<3>& row = rows[a];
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
template <class Real, int Dimension>
std::vector<CoarseRow<RigidModes<Dimension>::count>> probed_coarse_rows(
    const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs, int block,
    const std::vector<std::int32_t>& aggregate, const AggregateNodes& nodes,
    const std::vector<std::uint32_t>& member_start, const std::vector<std::uint32_t>& members,
    const std::vector<float>& arm, const LinearOperator& stiffness) {
  using Modes = RigidModes<Dimension>;
  constexpr int modes = Modes::count, D = Dimension;
  const auto& p = body.particles;
  const std::size_t n = body.size(), aggregates = nodes.size();
  const std::vector<LatticeOffset> offsets = coupled_offsets(body.stencil());
  int extent = 0;  // E: cells an axis that K couples across
  for (const LatticeOffset& o : offsets)
    extent = std::max({extent, std::abs(o.di), std::abs(o.dj), std::abs(o.dk)});
  const int reach = (extent + block - 1) / block;  // blocks an axis a row of K reaches
  const int period = reach == 1 && block >= 2 * extent ? 2 : 2 * reach + 1;  // block colours an axis
  const int side = 2 * reach + 1;
  int places = 1, block_colours = 1;  // block offsets a row reaches; colours of first parts
  for (int d = 0; d < D; ++d) places *= side, block_colours *= period;
  const auto cell_of = [&](std::size_t q, int d) {
    if constexpr (D == 3)
      if (d == 2) return p.k[q];
    return d == 0 ? p.i[q] : p.j[q];
  };
  const auto block_of = [&](std::size_t a, int d) {
    return d == 0 ? nodes.i[a] : d == 1 ? nodes.j[a] : nodes.k[a];
  };
  const auto wrap = [](int c, int m) { return ((c % m) + m) % m; };

  // The first part of every block, on a dense grid of the blocks.
  std::array<int, 3> lo{0, 0, 0}, blocks{1, 1, 1};
  for (int d = 0; d < D; ++d) {
    int l = 0, h = -1;
    for (std::size_t a = 0; a < aggregates; ++a)
      if (a == 0 || block_of(a, d) < l) l = block_of(a, d);
    for (std::size_t a = 0; a < aggregates; ++a) h = std::max(h, block_of(a, d));
    lo[std::size_t(d)] = l, blocks[std::size_t(d)] = h - l + 1;
  }
  const std::size_t grid_size = std::size_t(blocks[0]) * std::size_t(blocks[1]) * std::size_t(blocks[2]);
  std::vector<std::int32_t> first_part(grid_size, -1);
  const auto grid = [&](const int* c) {
    return (std::size_t(c[2] - lo[2]) * std::size_t(blocks[1]) + std::size_t(c[1] - lo[1])) *
               std::size_t(blocks[0]) +
           std::size_t(c[0] - lo[0]);
  };
  for (std::size_t a = 0; a < aggregates; ++a)
    if (nodes.part[a] == 0) {
      const int c[3] = {block_of(a, 0), block_of(a, 1), D == 3 ? block_of(a, 2) : 0};
      first_part[grid(c)] = std::int32_t(a);
    }
  // The first part of the block at `place` (sum over d of (o_d + reach) side^d) from b's, or -1.
  const auto neighbour = [&](std::size_t b, int place) -> std::int32_t {
    int c[3] = {0, 0, 0};
    for (int d = 0, rest = place; d < D; ++d, rest /= side) {
      c[d] = block_of(b, d) + rest % side - reach;
      if (c[d] < lo[std::size_t(d)] || c[d] >= lo[std::size_t(d)] + blocks[std::size_t(d)]) return -1;
    }
    return first_part[grid(c)];
  };

  // Colours: a first part its block's; the further parts greedily, each unlike every further part
  // within two couplings of it (through any aggregate both couple to).
  std::vector<int> colour(aggregates, -1);
  for (std::size_t a = 0; a < aggregates; ++a)
    if (nodes.part[a] == 0) {
      int c = 0;
      for (int d = D - 1; d >= 0; --d) c = c * period + wrap(block_of(a, d), period);
      colour[a] = c;
    }
  std::vector<std::uint32_t> further;
  for (std::size_t a = 0; a < aggregates; ++a)
    if (nodes.part[a] != 0) further.push_back(std::uint32_t(a));
  // The aggregates each further part couples to, itself included, and the other way round.
  std::vector<std::vector<std::uint32_t>> couples(further.size()), met_by(aggregates);
  for_each_chunk(further.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      const std::uint32_t a = further[f];
      auto& list = couples[f];
      list.push_back(a);
      for (std::uint32_t e = member_start[a]; e < member_start[a + 1]; ++e)
        for (const LatticeOffset& o : offsets)
          if (const std::int32_t r = find_cell(body, members[e], o); r >= 0)
            list.push_back(std::uint32_t(aggregate[std::size_t(r)]));
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
  });
  for (std::size_t f = 0; f < further.size(); ++f)
    for (const std::uint32_t b : couples[f]) met_by[b].push_back(further[f]);
  int colours = block_colours;
  std::vector<int> taken;
  for (std::size_t f = 0; f < further.size(); ++f) {
    taken.clear();
    for (const std::uint32_t b : couples[f])
      for (const std::uint32_t g : met_by[b])
        if (colour[g] >= 0) taken.push_back(colour[g]);
    int c = block_colours;
    while (std::find(taken.begin(), taken.end(), c) != taken.end()) ++c;
    colour[further[f]] = c;
    colours = std::max(colours, c + 1);
  }

  // The rows' entries: each aggregate itself, the first parts of the blocks its rows reach (their
  // entries by place), the further parts that couple to it.
  std::vector<CoarseRow<modes>> rows(aggregates);
  std::vector<std::int32_t> entry_at(aggregates * std::size_t(places), -1);
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      rows[b].entry(std::uint32_t(b));
      for (int place = 0; place < places; ++place)
        if (const std::int32_t a = neighbour(b, place); a >= 0)
          entry_at[b * std::size_t(places) + std::size_t(place)] =
              std::int32_t(rows[b].entry(std::uint32_t(a)));
      for (const std::uint32_t g : met_by[b]) rows[b].entry(g);
    }
  });

  std::vector<std::int16_t> sees(n, -1);  // the place of the coloured block a particle's row reaches
  std::vector<double> sums(aggregates * std::size_t(places * modes));
  Eigen::VectorXd v(dofs.count), kv;
  for (int c = 0; c < colours; ++c) {
    if (std::find(colour.begin(), colour.end(), c) == colour.end()) continue;
    const bool of_blocks = c < block_colours;
    if (of_blocks) {
      int want[3] = {0, 0, 0};
      for (int d = 0, rest = c; d < D; ++d, rest /= period) want[d] = rest % period;
      for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b)
          for (std::uint32_t e = member_start[b]; e < member_start[b + 1]; ++e) {
            const std::size_t q = members[e];
            int place = 0, scale = 1;
            for (int d = 0; d < D && place >= 0; ++d, scale *= side) {
              int found = -1;
              for (int o = -reach; o <= reach && found < 0; ++o) {
                const int first = block * (block_of(b, d) + o), cell = cell_of(q, d);
                if (wrap(block_of(b, d) + o, period) == want[d] && cell + extent >= first &&
                    cell - extent <= first + block - 1)
                  found = o + reach;
              }
              place = found < 0 ? -1 : place + found * scale;
            }
            sees[q] = std::int16_t(place);
          }
      });
    }
    for (int m = 0; m < modes; ++m) {
      // v = the mode m of every aggregate of colour c.
      v.setZero();
      for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
        for (std::size_t q = begin; q < end; ++q) {
          if (colour[std::size_t(aggregate[q])] != c) continue;
          double t[modes];
          Modes::mode(m, &arm[std::size_t(D) * q], t);
          for (int d = 0; d < modes; ++d)
            if (const int e = dofs.at(q, d); e >= 0) v[e] = t[d];
        }
      });
      stiffness(v, kv);
      // Row (b, mode r) of A_c, column (a, m): summed by the place of a (first parts), or over all
      // of b's particles (the one further part of the colour that couples to b).
      for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
          std::int32_t only = -1;
          if (!of_blocks) {
            for (const std::uint32_t g : met_by[b])
              if (colour[g] == c) only = std::int32_t(g);
            if (only < 0) continue;
          }
          double* sum = &sums[b * std::size_t(places * modes)];
          std::fill(sum, sum + places * modes, 0.0);
          for (std::uint32_t e = member_start[b]; e < member_start[b + 1]; ++e) {
            const std::size_t q = members[e];
            if (of_blocks && sees[q] < 0) continue;  // its row meets no coloured cell
            double* s = sum + (of_blocks ? modes * sees[q] : 0);
            for (int r = 0; r < modes; ++r) {
              double t[modes];
              Modes::mode(r, &arm[std::size_t(D) * q], t);
              for (int d = 0; d < modes; ++d)
                if (const int k = dofs.at(q, d); k >= 0) s[r] += t[d] * kv[k];
            }
          }
          CoarseRow<modes>& row = rows[b];
          if (!of_blocks) {
            auto& block_entries = row.at(std::uint32_t(only));
            for (int r = 0; r < modes; ++r) block_entries[std::size_t(modes * r + m)] = sum[r];
            continue;
          }
          for (int place = 0; place < places; ++place) {
            const std::int32_t e = entry_at[b * std::size_t(places) + std::size_t(place)];
            if (e < 0 || colour[row.column[std::size_t(e)]] != c) continue;
            for (int r = 0; r < modes; ++r)
              row.block[std::size_t(e)][std::size_t(modes * r + m)] = sum[modes * place + r];
          }
        }
      });
    }
  }
  return rows;
}

// A_c in compressed row storage from its rows, at once and at its size: the blocks of each row's
// aggregates in column order, their nonzeros only (a coarse unknown with no free fine unknown
// gets an identity row, so that A_c stays regular). Counted first, so that the storage is
// allocated once (inserting into reserved rows, then compressing, held two copies at the peak).
template <int Modes>
RowMatrix compressed_rows(std::vector<CoarseRow<Modes>>& rows) {
  const std::size_t aggregates = rows.size();
  const int size = int(Modes * aggregates);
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
      for (int m = 0; m < Modes; ++m)
        if (const double value = rows[b].block[e][std::size_t(Modes * r + m)]; value != 0)
          f(int(Modes * rows[b].column[e]) + m, value), used = true;
    if (!used) f(int(Modes * b) + r, 1.0);
  };
  RowMatrix a(size, size);
  std::vector<int> start(std::size_t(size) + 1, 0);
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b)
      for (int r = 0; r < Modes; ++r) {
        int count = 0;
        row_entries(b, r, [&](int, double) { ++count; });
        start[Modes * b + std::size_t(r) + 1] = count;
      }
  });
  for (std::size_t k = 0; k + 1 < start.size(); ++k) start[k + 1] += start[k];
  a.resizeNonZeros(start.back());
  std::copy(start.begin(), start.end(), a.outerIndexPtr());
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b)
      for (int r = 0; r < Modes; ++r) {
        int at = start[Modes * b + std::size_t(r)];
        row_entries(b, r, [&](int column, double value) {
          a.innerIndexPtr()[at] = column;
          a.valuePtr()[at] = value;
          ++at;
        });
      }
  });
  std::vector<CoarseRow<Modes>>().swap(rows);
  a.makeCompressed();
  return a;
}

}  // namespace

template <class Real, int Dimension>
std::vector<float> inverted_diagonal_blocks(const Body<Real, Dimension>& body, Kinematics kinematics,
                                            const DofMap<Dimension>& dofs,
                                            const std::type_identity_t<StateViewOf<Real, Dimension>>* state) {
  constexpr int n = ParticleFlags<Dimension>::dofs;
  using Block = Eigen::Matrix<double, n, n, Eigen::RowMajor>;
  std::vector<float> out(std::size_t(n * n) * body.size(), 0.0f);
  const auto invert = [&](std::size_t q, const double* entries) {
    Block b = Eigen::Map<const Block>(entries);
    for (int d = 0; d < n; ++d)
      if (dofs.at(q, d) < 0) b.row(d).setZero(), b.col(d).setZero(), b(d, d) = 1;
    Block inv;
    if constexpr (n <= 4) {
      bool invertible = false;
      b.computeInverseWithCheck(inv, invertible);
      if (!invertible) inv = b.diagonal().cwiseAbs().cwiseMax(1e-300).cwiseInverse().asDiagonal();
    } else {
      inv = b.inverse();
    }
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) out[std::size_t(n * n) * q + std::size_t(n * r + c)] = float(inv(r, c));
  };
  if constexpr (Dimension == 2) {
    if (kinematics == Kinematics::small) {
      linear_diagonal_blocks(body, invert);
      return out;
    }
  }
  tangent_diagonal_blocks(body, kinematics, invert, state);
  return out;
}

template <int Dimension>
void apply_block_jacobi(const std::vector<float>& blocks, const DofMap<Dimension>& dofs,
                        const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  constexpr int n = ParticleFlags<Dimension>::dofs;
  out.resize(v.size());
  for_each_chunk(dofs.equation.size() / n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const float* inv = &blocks[std::size_t(n * n) * q];
      double in[n] = {};
      for (int d = 0; d < n; ++d)
        if (const int e = dofs.at(q, d); e >= 0) in[d] = v[e];
      for (int d = 0; d < n; ++d)
        if (const int e = dofs.at(q, d); e >= 0) {
          double s = inv[n * d] * in[0];
          for (int k = 1; k < n; ++k) s += inv[n * d + k] * in[k];
          out[e] = s;
        }
    }
  });
}

template <int Dimension>
template <class Real>
bool MultilevelPreconditioner<Dimension>::build(
    const Body<Real, Dimension>& body, const DofMap<Dimension>& dofs, int block, std::vector<float> jacobi,
    const LinearOperator& stiffness, bool symmetric,
    const std::type_identity_t<StateViewOf<Real, Dimension>>* deformed, const HierarchySettings& hierarchy) {
  constexpr int D = Dimension;
  dofs_ = &dofs;
  const std::size_t n = body.size();
  const auto& p = body.particles;
  // The rotation modes turn about the aggregates' centroids in the configuration K belongs to: a
  // rotation about reference arms is no rigid motion of a body that has turned.
  const auto position = [&](std::size_t q) {
    std::array<double, 3> x{body.x0(q) + (deformed ? double(deformed->ux[q]) : 0.0),
                            body.y0(q) + (deformed ? double(deformed->uy[q]) : 0.0), 0.0};
    if constexpr (D == 3) x[2] = body.z0(q) + (deformed ? double(deformed->uz[q]) : 0.0);
    return x;
  };
  jacobi_ = std::move(jacobi);

  // Aggregates: B^D lattice cells split into the parts joined through faces, numbered by first
  // appearance, at their particles' centroids (engine/solve/lattice_aggregates.h).
  LatticeAggregates lattice = group_into_aggregates(
      n, block,
      [&](std::size_t q) {
        const std::array<double, 3> x = position(q);
        if constexpr (D == 3)
          return LatticePoint{p.i[q], p.j[q], x[0], x[1], 1.0, true, p.k[q], x[2]};
        else
          return LatticePoint{p.i[q], p.j[q], x[0], x[1], 1.0, true};
      },
      [&](std::size_t q, auto&& joined) {
        for (int d = 0; d < D; ++d)
          for (const int side : {1, -1}) {
            LatticeOffset face;
            (d == 0 ? face.di : d == 1 ? face.dj : face.dk) = side;
            if (const std::int32_t r = find_cell(body, q, face); r >= 0) joined(std::size_t(r));
          }
      },
      D);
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
  arm_.resize(std::size_t(D) * n);
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = std::size_t(aggregate_[q]);
    const std::array<double, 3> x = position(q);
    const double centroid[3] = {nodes.x[a], nodes.y[a], nodes.z[a]};
    for (int d = 0; d < D; ++d)
      arm_[std::size_t(D) * q + std::size_t(d)] = float(x[std::size_t(d)] - centroid[d]);
  }
  // The coarse unknowns: mode m of aggregate a is unknowns a + m. A mode that touches no free
  // unknown (an aggregate inside a support) is still numbered; its row becomes identity.
  coarse_dofs_ = int(std::size_t(unknowns) * aggregates);
  // A_c of the square lattice's linear stiffness bond by bond; of any other K (the tangent at a
  // Newton iterate, the cubic lattice's), by probing its products.
  RowMatrix act;
  if constexpr (D == 2) {
    if (symmetric && !deformed) {
      std::vector<CoarseRow<3>> rows =
          linear_coarse_rows(body, dofs, aggregate_, member_start_, members_, arm_);
      act = compressed_rows(rows);
    }
  }
  if (act.rows() == 0) {
    const int extent = 2 * body.stencil().reach();
    if (block < extent)
      throw std::logic_error("MultilevelPreconditioner: aggregates of " + std::to_string(block) +
                             " cells are narrower than K's reach of " + std::to_string(extent));
    auto rows =
        probed_coarse_rows(body, dofs, block, aggregate_, nodes, member_start_, members_, arm_, stiffness);
    act = compressed_rows(rows);
    // The probes give a symmetric K's symmetry to round-off only, and the V-cycle is symmetric
    // (for conjugate gradients) only for a symmetric matrix.
    if (symmetric) {
      act = RowMatrix(0.5 * (act + RowMatrix(act.transpose())));
      act.makeCompressed();
    }
  }
  // Symmetric K: A_c is symmetric to round-off, and the Cholesky factorisation reads one triangle.
  return coarse_.build(std::move(act), std::move(nodes), symmetric, hierarchy);
}

template <int Dimension>
void MultilevelPreconditioner<Dimension>::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  apply_block_jacobi(jacobi_, *dofs_, r, z);
  add_coarse_correction(r, z);
}

template <int Dimension>
void MultilevelPreconditioner<Dimension>::add_coarse_correction(const Eigen::VectorXd& r,
                                                                Eigen::VectorXd& z) const {
  using Modes = RigidModes<Dimension>;
  constexpr int D = Dimension, n = unknowns;
  if (coarse_dofs_ == 0) return;
  // P^T r aggregate by aggregate, each over its particles in ascending order: the sums of a
  // serial loop over the particles, in parallel.
  const std::size_t aggregates = member_start_.size() - 1;
  Eigen::VectorXd rc(coarse_dofs_), zc;
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      double sum[n] = {};
      for (std::size_t k = member_start_[a]; k < member_start_[a + 1]; ++k) {
        const std::size_t q = members_[k];
        double v[n];
        for (int d = 0; d < n; ++d) {
          const int e = dofs_->at(q, d);
          v[d] = e >= 0 ? r[e] : 0;
        }
        Modes::restrict_add(&arm_[std::size_t(D) * q], v, sum);
      }
      for (int m = 0; m < n; ++m) rc[Eigen::Index(std::size_t(n) * a + std::size_t(m))] = sum[m];
    }
  });
  coarse_.apply(rc, zc);
  for_each_chunk(aggregate_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const double* c = zc.data() + std::size_t(n) * std::size_t(aggregate_[q]);
      double u[n];
      Modes::prolong(&arm_[std::size_t(D) * q], c, u);
      for (int d = 0; d < n; ++d)
        if (const int e = dofs_->at(q, d); e >= 0) z[e] += u[d];
    }
  });
}

template class MultilevelPreconditioner<2>;
template class MultilevelPreconditioner<3>;
template bool MultilevelPreconditioner<2>::build(const Body<float, 2>&, const DofMap<2>&, int,
                                                 std::vector<float>, const LinearOperator&, bool,
                                                 const kernels::StateView<float>*, const HierarchySettings&);
template bool MultilevelPreconditioner<2>::build(const Body<double, 2>&, const DofMap<2>&, int,
                                                 std::vector<float>, const LinearOperator&, bool,
                                                 const kernels::StateView<double>*, const HierarchySettings&);
template bool MultilevelPreconditioner<3>::build(const Body<float, 3>&, const DofMap<3>&, int,
                                                 std::vector<float>, const LinearOperator&, bool,
                                                 const kernels::StateView3<float>*, const HierarchySettings&);
template bool MultilevelPreconditioner<3>::build(const Body<double, 3>&, const DofMap<3>&, int,
                                                 std::vector<float>, const LinearOperator&, bool,
                                                 const kernels::StateView3<double>*,
                                                 const HierarchySettings&);
template std::vector<float> inverted_diagonal_blocks(const Body<float, 2>&, Kinematics, const DofMap<2>&,
                                                     const kernels::StateView<float>*);
template std::vector<float> inverted_diagonal_blocks(const Body<double, 2>&, Kinematics, const DofMap<2>&,
                                                     const kernels::StateView<double>*);
template std::vector<float> inverted_diagonal_blocks(const Body<float, 3>&, Kinematics, const DofMap<3>&,
                                                     const kernels::StateView3<float>*);
template std::vector<float> inverted_diagonal_blocks(const Body<double, 3>&, Kinematics, const DofMap<3>&,
                                                     const kernels::StateView3<double>*);
template void apply_block_jacobi(const std::vector<float>&, const DofMap<2>&, const Eigen::VectorXd&,
                                 Eigen::VectorXd&);
template void apply_block_jacobi(const std::vector<float>&, const DofMap<3>&, const Eigen::VectorXd&,
                                 Eigen::VectorXd&);

}  // namespace mpstopo
