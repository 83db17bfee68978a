#include "engine/solve/two_level_3d.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/model/force_evaluator.h"

namespace mpstopo {
namespace {

// Mode m of an aggregate at a particle with arm a (x - xc): its displacement and rotation.
// Translations m = 0, 1, 2; rotations about x, y, z for m = 3, 4, 5 (u = e x a, theta = e).
inline void mode_at(int m, const float* a, double out[6]) {
  std::fill(out, out + 6, 0.0);
  if (m < 3) {
    out[m] = 1;
    return;
  }
  const int axis = m - 3;
  const double e[3] = {axis == 0 ? 1.0 : 0.0, axis == 1 ? 1.0 : 0.0, axis == 2 ? 1.0 : 0.0};
  out[0] = e[1] * a[2] - e[2] * a[1];
  out[1] = e[2] * a[0] - e[0] * a[2];
  out[2] = e[0] * a[1] - e[1] * a[0];
  out[3 + axis] = 1;
}

// A_c from the probed blocks (dense[(27 b + o) 36 + 6 row + mode], the rows of aggregate b
// against the modes of its neighbour at offset o), symmetrised for a symmetric K (the probes give
// its symmetry to round-off only, and the V-cycle is symmetric for a symmetric matrix), in
// compressed rows at its exact size, and the hierarchy over it: its nodes the aggregates with
// coarse unknowns, at their blocks and centroids (those the rigid modes turn about), weighed by
// their particles, joined when two of their particles share a face.
template <class Real, class Neighbour>
bool build_hierarchy(const Body<Real, 3>& body, const std::vector<std::array<std::int32_t, 3>>& where,
                     const std::vector<std::array<double, 3>>& centroid,
                     const std::vector<std::uint32_t>& member_start,
                     const std::vector<std::int32_t>& coarse_first,
                     const std::vector<std::int32_t>& aggregate, const std::vector<double>& dense,
                     const Neighbour& neighbour, int coarse_dofs, bool symmetric,
                     const HierarchySettings& settings, AggregationHierarchy& hierarchy) {
  const std::size_t aggregates = where.size();
  const auto row_entries = [&](std::size_t b, int row, auto&& f) {
    std::array<std::pair<std::int32_t, int>, 27> columns{};  // (first coarse unknown, offset)
    int count = 0;
    for (int offset = 0; offset < 27; ++offset)
      if (const std::int32_t a = neighbour(b, offset); a >= 0 && coarse_first[std::size_t(a)] >= 0)
        columns[std::size_t(count++)] = {coarse_first[std::size_t(a)], offset};
    std::sort(columns.begin(), columns.begin() + count);
    bool used = false;
    for (int c = 0; c < count; ++c) {
      const auto [first, offset] = columns[std::size_t(c)];
      const std::size_t a = std::size_t(neighbour(b, offset));
      for (int mode = 0; mode < 6; ++mode) {
        const double here = dense[(27 * b + std::size_t(offset)) * 36 + std::size_t(6 * row + mode)];
        const double there = dense[(27 * a + std::size_t(26 - offset)) * 36 + std::size_t(6 * mode + row)];
        if (const double value = symmetric ? 0.5 * (here + there) : here; value != 0)
          f(first + mode, value), used = true;
      }
    }
    if (!used) f(coarse_first[b] + row, 1.0);  // a mode no free unknown moves: identity
  };
  RowMatrix a(coarse_dofs, coarse_dofs);
  {
    std::vector<int> start(std::size_t(coarse_dofs) + 1, 0);
    for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
      for (std::size_t b = begin; b < end; ++b)
        if (coarse_first[b] >= 0)
          for (int row = 0; row < 6; ++row) {
            int count = 0;
            row_entries(b, row, [&](int, double) { ++count; });
            start[std::size_t(coarse_first[b] + row) + 1] = count;
          }
    });
    for (std::size_t r = 0; r + 1 < start.size(); ++r) start[r + 1] += start[r];
    a.resizeNonZeros(start.back());
    std::copy(start.begin(), start.end(), a.outerIndexPtr());
    for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
      for (std::size_t b = begin; b < end; ++b)
        if (coarse_first[b] >= 0)
          for (int row = 0; row < 6; ++row) {
            int at = start[std::size_t(coarse_first[b] + row)];
            row_entries(b, row, [&](int column, double value) {
              a.innerIndexPtr()[at] = column;
              a.valuePtr()[at] = value;
              ++at;
            });
          }
    });
  }
  // The nodes: node coarse_first / 6 for each aggregate with coarse unknowns.
  AggregateNodes nodes;
  nodes.dimension = 3;
  const std::size_t count = std::size_t(coarse_dofs / 6);
  nodes.i.resize(count), nodes.j.resize(count), nodes.k.resize(count), nodes.part.assign(count, 0);
  nodes.x.assign(count, 0.0), nodes.y.assign(count, 0.0), nodes.z.assign(count, 0.0);
  nodes.weight.assign(count, 0.0);
  const auto node_of = [&](std::size_t q) -> std::int32_t {
    const std::int32_t first = coarse_first[std::size_t(aggregate[q])];
    return first < 0 ? -1 : first / 6;
  };
  for (std::size_t b = 0; b < aggregates; ++b)
    if (coarse_first[b] >= 0) {
      const std::size_t node = std::size_t(coarse_first[b] / 6);
      nodes.i[node] = where[b][0], nodes.j[node] = where[b][1], nodes.k[node] = where[b][2];
      nodes.x[node] = centroid[b][0], nodes.y[node] = centroid[b][1], nodes.z[node] = centroid[b][2];
      nodes.weight[node] = double(member_start[b + 1] - member_start[b]);
    }
  std::vector<std::vector<std::uint32_t>> joined(count);
  const LatticeStencil& stencil = body.stencil();
  for (int slot = 0; slot < stencil.size(); ++slot) {
    const LatticeOffset& o = stencil.offset(slot);
    if (std::abs(o.di) + std::abs(o.dj) + std::abs(o.dk) != 1) continue;  // faces only
    for (std::size_t q = 0; q < body.size(); ++q) {
      if (!body.bonds.has(slot, q)) continue;
      const std::int32_t m = node_of(q), l = node_of(std::size_t(body.bonds.at(slot, q)));
      if (m >= 0 && l >= 0 && m != l) joined[std::size_t(m)].push_back(std::uint32_t(l));
    }
  }
  set_adjacency(nodes, joined);
  return hierarchy.build(std::move(a), std::move(nodes), symmetric, settings);
}

}  // namespace

template <class Real>
bool TwoLevelPreconditioner3::build(const Body<Real, 3>& body, const DofMap<3>& dofs, int block,
                                    const LinearOperator& stiffness, std::size_t direct_limit,
                                    const HierarchySettings& hierarchy, bool about_state) {
  const auto start = std::chrono::steady_clock::now();
  dofs_ = &dofs;
  const std::size_t n = body.size();
  const auto& p = body.particles;
  const bool symmetric = !about_state;
  // Block Jacobi: each particle's free 6 x 6 block inverted (identity on its fixed unknowns).
  jacobi_.assign(36 * n, 0.0f);
  tangent_diagonal_blocks(body, about_state ? Kinematics::finite : Kinematics::small,
                          [&](std::size_t q, const double* b) {
                            Eigen::Matrix<double, 6, 6> k;
                            for (int r = 0; r < 6; ++r)
                              for (int c = 0; c < 6; ++c) {
                                const bool free = dofs.at(q, r) >= 0 && dofs.at(q, c) >= 0;
                                k(r, c) = free ? b[6 * r + c] : (r == c ? 1.0 : 0.0);
                              }
                            const Eigen::Matrix<double, 6, 6> inverse = k.inverse();
                            for (int r = 0; r < 6; ++r)
                              for (int c = 0; c < 6; ++c)
                                jacobi_[36 * q + std::size_t(6 * r + c)] = float(inverse(r, c));
                          });
  // Aggregates: the cells of each block of B^3 on a dense grid of blocks.
  std::array<std::int32_t, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<std::int32_t>::max());
  hi.fill(std::numeric_limits<std::int32_t>::min());
  const Column<std::int32_t>* cell[3] = {&p.i, &p.j, &p.k};
  for (std::size_t q = 0; q < n; ++q)
    for (int a = 0; a < 3; ++a)
      lo[std::size_t(a)] = std::min(lo[std::size_t(a)], (*cell[a])[q]),
      hi[std::size_t(a)] = std::max(hi[std::size_t(a)], (*cell[a])[q]);
  std::array<long long, 3> blocks{};
  for (int a = 0; a < 3; ++a) blocks[std::size_t(a)] = (hi[std::size_t(a)] - lo[std::size_t(a)]) / block + 1;
  const auto block_of = [&](std::size_t q, int a) { return ((*cell[a])[q] - lo[std::size_t(a)]) / block; };
  const auto grid_index = [&](long long bi, long long bj, long long bk) {
    return std::size_t((bk * blocks[1] + bj) * blocks[0] + bi);
  };
  std::vector<std::int32_t> number(std::size_t(blocks[0] * blocks[1] * blocks[2]), -1);
  std::vector<std::array<std::int32_t, 3>> where;  // each aggregate's block
  aggregate_.assign(n, -1);
  for (std::size_t q = 0; q < n; ++q) {
    std::int32_t& a = number[grid_index(block_of(q, 0), block_of(q, 1), block_of(q, 2))];
    if (a < 0)
      a = std::int32_t(where.size()), where.push_back({block_of(q, 0), block_of(q, 1), block_of(q, 2)});
    aggregate_[q] = a;
  }
  const std::size_t aggregates = where.size();
  member_start_.assign(aggregates + 1, 0);
  for (std::size_t q = 0; q < n; ++q) ++member_start_[std::size_t(aggregate_[q]) + 1];
  for (std::size_t a = 0; a < aggregates; ++a) member_start_[a + 1] += member_start_[a];
  members_.assign(n, 0);
  std::vector<std::uint32_t> fill(member_start_.begin(), member_start_.end() - 1);
  for (std::size_t q = 0; q < n; ++q) members_[fill[std::size_t(aggregate_[q])]++] = std::uint32_t(q);
  // Each aggregate's centroid and its particles' arms from it, in the configuration K belongs to:
  // the rotation modes turn about the centroids there (about the reference, they are no rigid
  // motion of a body that has turned). One loop for either configuration, given the coordinates
  // as three functions, so that the reference's x0 - c keeps the rounding it had before the
  // deformed one existed (the compiler fuses it; through a shared conditional it did not, and the
  // linear preconditioner, every 3D design's, would have changed in its last bits).
  arm_.assign(3 * n, 0.0f);
  std::vector<std::array<double, 3>> centroid(aggregates);
  const auto place = [&](const auto& px, const auto& py, const auto& pz) {
    for (std::size_t a = 0; a < aggregates; ++a) {
      double c[3] = {0, 0, 0};
      const double count = double(member_start_[a + 1] - member_start_[a]);
      for (std::uint32_t m = member_start_[a]; m < member_start_[a + 1]; ++m)
        c[0] += px(members_[m]) / count, c[1] += py(members_[m]) / count, c[2] += pz(members_[m]) / count;
      for (std::uint32_t m = member_start_[a]; m < member_start_[a + 1]; ++m) {
        const std::size_t q = members_[m];
        arm_[3 * q] = float(px(q) - c[0]), arm_[3 * q + 1] = float(py(q) - c[1]),
                 arm_[3 * q + 2] = float(pz(q) - c[2]);
      }
      centroid[a] = {c[0], c[1], c[2]};
    }
  };
  if (about_state)
    place([&](std::size_t q) { return body.x0(q) + double(p.ux[q]); },
          [&](std::size_t q) { return body.y0(q) + double(p.uy[q]); },
          [&](std::size_t q) { return body.z0(q) + double(p.uz[q]); });
  else
    place([&](std::size_t q) { return body.x0(q); }, [&](std::size_t q) { return body.y0(q); },
          [&](std::size_t q) { return body.z0(q); });
  // An aggregate whose every unknown is held (a clamp) has no coarse unknowns; the others six.
  coarse_first_.assign(aggregates, -1);
  coarse_dofs_ = 0;
  for (std::size_t a = 0; a < aggregates; ++a) {
    bool any = false;
    for (std::uint32_t m = member_start_[a]; m < member_start_[a + 1] && !any; ++m)
      for (int d = 0; d < 6; ++d) any = any || dofs.at(members_[m], d) >= 0;
    if (any) coarse_first_[a] = coarse_dofs_, coarse_dofs_ += 6;
  }
  // Probing: for each colour and mode, v = the sum of the mode over the colour's aggregates, and
  // w = K v. A row of aggregate b reaches the cells within `extent` of it (two bonds), so it sees
  // at most one aggregate of the colour (see the header); its entries of T_b^T w are summed
  // separately for each aggregate a beside b, giving A_c(b, a) for the aggregate its rows see.
  const int extent = 2 * body.stencil().reach();
  if (block < extent)
    throw std::logic_error("TwoLevelPreconditioner3: aggregates of " + std::to_string(block) +
                           " cells are narrower than K's reach of " + std::to_string(extent));
  const int period = block >= 2 * extent ? 2 : 3;  // colours per axis
  const auto reached = [&](std::size_t q, std::size_t b, int d, int colour_d) {
    // The block offset (-1, 0 or 1) along axis d of the aggregate of colour_d that particle q of
    // aggregate b reaches, or 2 if none.
    const int at = (*cell[d])[q] - lo[std::size_t(d)] - block * where[b][std::size_t(d)];
    for (int o = -1; o <= 1; ++o) {
      const long long c = where[b][std::size_t(d)] + o;
      if (((c % period) + period) % period != colour_d) continue;
      if ((o == -1 && at < extent) || o == 0 || (o == 1 && at > block - 1 - extent)) return o;
    }
    return 2;
  };
  // The neighbour of aggregate b at block offset o (0 .. 26, o = ((dk + 1) 3 + dj + 1) 3 + di + 1),
  // or -1.
  const auto neighbour = [&](std::size_t b, int offset) -> std::int32_t {
    const long long at[3] = {where[b][0] + offset % 3 - 1, where[b][1] + (offset / 3) % 3 - 1,
                             where[b][2] + offset / 9 - 1};
    if (at[0] < 0 || at[1] < 0 || at[2] < 0 || at[0] >= blocks[0] || at[1] >= blocks[1] || at[2] >= blocks[2])
      return -1;
    return number[grid_index(at[0], at[1], at[2])];
  };
  // The entries found: as triplets for the factorisation, or, for the hierarchy, in a block of
  // 6 x 6 for each aggregate and offset (dense[(27 b + o) 36 + 6 row + mode]), from which A_c is
  // laid out row by row at its exact size.
  multilevel_ = std::size_t(coarse_dofs_) > direct_limit;
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> dense(multilevel_ ? aggregates * 27 * 36 : 0, 0.0);
  std::vector<std::array<double, 6 * 27>> sums(aggregates);
  std::vector<std::int8_t> sees(n);
  Eigen::VectorXd v(dofs.count), w;
  const int colours = period * period * period;
  for (int colour = 0; colour < colours; ++colour) {
    const int want[3] = {colour % period, (colour / period) % period, colour / (period * period)};
    const auto coloured = [&](std::size_t a) {
      return where[a][0] % period == want[0] && where[a][1] % period == want[1] &&
             where[a][2] % period == want[2] && coarse_first_[a] >= 0;
    };
    bool present = false;
    for (std::size_t a = 0; a < aggregates && !present; ++a) present = coloured(a);
    if (!present) continue;
    // Which block offset each particle's row of K sees of this colour (0 .. 26), or -1: the
    // colour's, not the mode's, so found once for its six products.
    for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
      for (std::size_t b = begin; b < end; ++b)
        for (std::uint32_t m = member_start_[b]; m < member_start_[b + 1]; ++m) {
          const std::size_t q = members_[m];
          int o[3];
          for (int d = 0; d < 3; ++d) o[d] = reached(q, b, d, want[d]);
          sees[q] = o[0] == 2 || o[1] == 2 || o[2] == 2
                        ? std::int8_t(-1)
                        : std::int8_t(((o[2] + 1) * 3 + o[1] + 1) * 3 + o[0] + 1);
        }
    });
    for (int mode = 0; mode < 6; ++mode) {
      v.setZero();
      for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
        for (std::size_t q = begin; q < end; ++q) {
          if (!coloured(std::size_t(aggregate_[q]))) continue;
          double t[6];
          mode_at(mode, &arm_[3 * q], t);
          for (int d = 0; d < 6; ++d)
            if (const int e = dofs.at(q, d); e >= 0) v[e] = t[d];
        }
      });
      stiffness(v, w);
      // T_b^T w, a sum for each block offset (in the order of restrict_to's single sum).
      for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
          if (coarse_first_[b] < 0) continue;
          auto& sum = sums[b];
          sum.fill(0.0);
          for (std::uint32_t m = member_start_[b]; m < member_start_[b + 1]; ++m) {
            const std::size_t q = members_[m];
            if (sees[q] < 0) continue;  // its row of K meets no coloured cell
            double* s = &sum[std::size_t(6 * sees[q])];
            for (int row = 0; row < 6; ++row) {
              double t[6];
              mode_at(row, &arm_[3 * q], t);
              for (int d = 0; d < 6; ++d)
                if (const int e = dofs.at(q, d); e >= 0) s[row] += t[d] * w[e];
            }
          }
        }
      });
      for (std::size_t b = 0; b < aggregates; ++b) {
        if (coarse_first_[b] < 0) continue;
        for (int offset = 0; offset < 27; ++offset) {
          const std::int32_t a = neighbour(b, offset);
          if (a < 0 || !coloured(std::size_t(a))) continue;
          for (int row = 0; row < 6; ++row) {
            const double value = sums[b][std::size_t(6 * offset + row)];
            if (multilevel_)
              dense[(27 * b + std::size_t(offset)) * 36 + std::size_t(6 * row + mode)] = value;
            else if (value != 0)
              entries.emplace_back(coarse_first_[b] + row, coarse_first_[std::size_t(a)] + mode, value);
          }
        }
      }
    }
  }
  std::vector<std::array<double, 6 * 27>>().swap(sums);
  bool ok = false;
  if (!multilevel_) {
    SparseTransposed coarse(coarse_dofs_, coarse_dofs_);
    coarse.setFromTriplets(entries.begin(), entries.end());
    // The factorisation reads K^T column by column: A_c^T, which for a symmetric K is A_c (one
    // triangle read).
    ok = symmetric ? coarse_.factor(coarse, true)
                   : coarse_.factor(SparseTransposed(coarse.transpose()), false);
  } else {
    ok = build_hierarchy(
        body, where, centroid, member_start_, coarse_first_, aggregate_, dense,
        [&](std::size_t b, int offset) { return neighbour(b, offset); }, coarse_dofs_, symmetric, hierarchy,
        hierarchy_);
  }
  setup_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return ok;
}

void TwoLevelPreconditioner3::restrict_to(const Eigen::VectorXd& v, Eigen::VectorXd& c) const {
  c.setZero(coarse_dofs_);
  const std::size_t aggregates = member_start_.size() - 1;
  for_each_chunk(aggregates, [&](std::size_t begin, std::size_t end) {
    for (std::size_t a = begin; a < end; ++a) {
      if (coarse_first_[a] < 0) continue;
      double sum[6] = {0, 0, 0, 0, 0, 0};
      for (std::uint32_t m = member_start_[a]; m < member_start_[a + 1]; ++m) {
        const std::size_t q = members_[m];
        for (int mode = 0; mode < 6; ++mode) {
          double t[6];
          mode_at(mode, &arm_[3 * q], t);
          for (int d = 0; d < 6; ++d)
            if (const int e = dofs_->at(q, d); e >= 0) sum[mode] += t[d] * v[e];
        }
      }
      for (int mode = 0; mode < 6; ++mode) c[coarse_first_[a] + mode] = sum[mode];
    }
  });
}

void TwoLevelPreconditioner3::prolong(const Eigen::VectorXd& c, Eigen::VectorXd& v) const {
  for_each_chunk(aggregate_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const std::int32_t first = coarse_first_[std::size_t(aggregate_[q])];
      if (first < 0) continue;
      double u[6] = {0, 0, 0, 0, 0, 0};
      for (int mode = 0; mode < 6; ++mode) {
        double t[6];
        mode_at(mode, &arm_[3 * q], t);
        for (int d = 0; d < 6; ++d) u[d] += t[d] * c[first + mode];
      }
      for (int d = 0; d < 6; ++d)
        if (const int e = dofs_->at(q, d); e >= 0) v[e] += u[d];
    }
  });
}

void TwoLevelPreconditioner3::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  z.resize(r.size());
  // Block Jacobi.
  for_each_chunk(aggregate_.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t q = begin; q < end; ++q) {
      const float* inv = &jacobi_[36 * q];
      double in[6] = {0, 0, 0, 0, 0, 0};
      for (int d = 0; d < 6; ++d)
        if (const int e = dofs_->at(q, d); e >= 0) in[d] = r[e];
      for (int d = 0; d < 6; ++d)
        if (const int e = dofs_->at(q, d); e >= 0) {
          double s = 0;
          for (int k = 0; k < 6; ++k) s += double(inv[6 * d + k]) * in[k];
          z[e] = s;
        }
    }
  });
  add_coarse_correction(r, z);
}

void TwoLevelPreconditioner3::add_coarse_correction(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  if (coarse_dofs_ == 0) return;
  Eigen::VectorXd c, y;
  restrict_to(r, c);
  if (multilevel_)
    hierarchy_.apply(c, y);
  else if (!coarse_.solve(c, y))
    return;
  prolong(y, z);
}

template bool TwoLevelPreconditioner3::build(const Body<float, 3>&, const DofMap<3>&, int,
                                             const LinearOperator&, std::size_t, const HierarchySettings&,
                                             bool);
template bool TwoLevelPreconditioner3::build(const Body<double, 3>&, const DofMap<3>&, int,
                                             const LinearOperator&, std::size_t, const HierarchySettings&,
                                             bool);

}  // namespace mpstopo
