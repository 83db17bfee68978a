#include "engine/solve/aggregation_hierarchy.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>

#include "engine/model/force_evaluator.h"

namespace mpstopo {
namespace {

// A node whose rows hold nothing but their diagonal (an aggregate inside a support, whose rows
// the first level made identity) is solved exactly by the smoother and joins no aggregate.
std::vector<bool> coupled_nodes(const RowMatrix& a, int dofs_per_node) {
  std::vector<bool> coupled(std::size_t(a.rows() / dofs_per_node), false);
  for (int row = 0; row < a.rows(); ++row)
    for (RowMatrix::InnerIterator it(a, row); it; ++it)
      if (it.col() != row && it.value() != 0) coupled[std::size_t(row / dofs_per_node)] = true;
  return coupled;
}

// T on the cubic lattice: a node's translation t + psi x arm and rotation psi from its aggregate's
// (t, psi), arm = the node's centroid less the aggregate's.
RowMatrix tentative_prolongator_3d(const AggregateNodes& nodes, const AggregateNodes& next,
                                   const std::vector<std::int32_t>& aggregate_of) {
  RowMatrix t(Eigen::Index(6 * nodes.size()), Eigen::Index(6 * next.size()));
  t.reserve(Eigen::VectorXi::Constant(t.rows(), 3));
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const int a = aggregate_of[k];
    if (a < 0) continue;
    const int row = int(6 * k), col = 6 * a;
    const double arm[3] = {nodes.x[k] - next.x[std::size_t(a)], nodes.y[k] - next.y[std::size_t(a)],
                           nodes.z[k] - next.z[std::size_t(a)]};
    // (psi x arm)_d = psi_{d+1} arm_{d+2} - psi_{d+2} arm_{d+1}: columns in ascending order.
    for (int d = 0; d < 3; ++d) {
      const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
      double entry[6] = {0, 0, 0, 0, 0, 0};
      entry[d] = 1;
      entry[3 + d1] = arm[d2];
      entry[3 + d2] = -arm[d1];
      for (int c = 0; c < 6; ++c)
        if (entry[c] != 0) t.insert(row + d, col + c) = entry[c];
    }
    for (int d = 0; d < 3; ++d) t.insert(row + 3 + d, col + 3 + d) = 1;
  }
  t.makeCompressed();
  return t;
}

// T: each node's dofs from its aggregate's rigid motion (see the header).
RowMatrix tentative_prolongator(const AggregateNodes& nodes, const AggregateNodes& next,
                                const std::vector<std::int32_t>& aggregate_of) {
  if (nodes.dimension == 3) return tentative_prolongator_3d(nodes, next, aggregate_of);
  RowMatrix t(Eigen::Index(3 * nodes.size()), Eigen::Index(3 * next.size()));
  t.reserve(Eigen::VectorXi::Constant(t.rows(), 2));
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const int a = aggregate_of[k];
    if (a < 0) continue;
    const int row = int(3 * k), col = 3 * a;
    const double arm_x = nodes.x[k] - next.x[std::size_t(a)], arm_y = nodes.y[k] - next.y[std::size_t(a)];
    t.insert(row, col) = 1;
    if (arm_y != 0) t.insert(row, col + 2) = -arm_y;
    t.insert(row + 1, col + 1) = 1;
    if (arm_x != 0) t.insert(row + 1, col + 2) = arm_x;
    t.insert(row + 2, col + 2) = 1;
  }
  t.makeCompressed();
  return t;
}

Eigen::VectorXd inverse_diagonal(const RowMatrix& a) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(a.rows());
  for (int row = 0; row < a.rows(); ++row)
    for (RowMatrix::InnerIterator it(a, row); it; ++it)
      if (it.col() == row && it.value() > 0) d[row] = 1 / it.value();
  return d;
}

// out = a x, rows in parallel (each row's sum in its own order: independent of the threads).
void multiply(const RowMatrix& a, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  out.resize(a.rows());
  for_each_chunk(std::size_t(a.rows()), [&](std::size_t begin, std::size_t end) {
    for (std::size_t row = begin; row < end; ++row) {
      double s = 0;
      for (RowMatrix::InnerIterator it(a, Eigen::Index(row)); it; ++it) s += it.value() * x[it.col()];
      out[Eigen::Index(row)] = s;
    }
  });
}

// The largest eigenvalue of D^-1 A by power iteration from a fixed start (the same every run):
// 20 steps give it to a few percent, enough for the smoothing's damping.
double largest_eigenvalue(const RowMatrix& a, const Eigen::VectorXd& inv_diag) {
  Eigen::VectorXd v(a.rows());
  for (Eigen::Index k = 0; k < v.size(); ++k) v[k] = 1.0 + 0.5 * std::sin(double(k) * 0.7548776662);
  double lambda = 0;
  for (int step = 0; step < 20; ++step) {
    v /= v.norm();
    Eigen::VectorXd w;
    multiply(a, v, w);
    w = inv_diag.asDiagonal() * w;
    lambda = w.norm();
    if (!(lambda > 0)) return 0;
    v = w;
  }
  return lambda;
}

// a b, row by row into storage of the exact size: a first pass counts each row's entries, the
// second fills them, both in parallel by rows. Eigen's general product grows its result by reallocation and
// builds a row-major one through a transposed temporary: at 10^6 particles that was 275 MB at the peak of the
// whole solve. Each row's sums run in a fixed order.
RowMatrix product(const RowMatrix& a, const RowMatrix& b) {
  const Eigen::Index rows = a.rows(), cols = b.cols();
  // Rows in parallel: each thread marks the columns of its rows in its own arrays, stamped with
  // the row, so that the arrays need no clearing between rows.
  struct Scratch {
    std::vector<int> marker;
    std::vector<double> value;
    std::vector<int> touched;
  };
  tbb::enumerable_thread_specific<Scratch> scratch([cols] {
    return Scratch{std::vector<int>(std::size_t(cols), -1), std::vector<double>(std::size_t(cols), 0.0), {}};
  });
  std::vector<int> row_start(std::size_t(rows) + 1, 0);
  for_each_chunk(std::size_t(rows), [&](std::size_t begin, std::size_t end) {
    std::vector<int>& marker = scratch.local().marker;
    for (std::size_t r = begin; r < end; ++r) {
      int count = 0;
      for (RowMatrix::InnerIterator ia(a, Eigen::Index(r)); ia; ++ia)
        for (RowMatrix::InnerIterator ib(b, ia.col()); ib; ++ib)
          if (marker[std::size_t(ib.col())] != int(r)) marker[std::size_t(ib.col())] = int(r), ++count;
      row_start[r + 1] = count;
    }
  });
  for (std::size_t r = 0; r < std::size_t(rows); ++r) row_start[r + 1] += row_start[r];
  RowMatrix out(rows, cols);
  out.resizeNonZeros(row_start.back());
  // The second pass stamps rows as -2 - r, apart from the first pass's stamps.
  for_each_chunk(std::size_t(rows), [&](std::size_t begin, std::size_t end) {
    Scratch& s = scratch.local();
    for (std::size_t r = begin; r < end; ++r) {
      const int stamp = -2 - int(r);
      s.touched.clear();
      for (RowMatrix::InnerIterator ia(a, Eigen::Index(r)); ia; ++ia)
        for (RowMatrix::InnerIterator ib(b, ia.col()); ib; ++ib) {
          const std::size_t col = std::size_t(ib.col());
          if (s.marker[col] != stamp) s.marker[col] = stamp, s.value[col] = 0, s.touched.push_back(int(col));
          s.value[col] += ia.value() * ib.value();
        }
      std::sort(s.touched.begin(), s.touched.end());
      int at = row_start[r];
      for (const int col : s.touched) {
        out.innerIndexPtr()[at] = col;
        out.valuePtr()[at] = s.value[std::size_t(col)];
        ++at;
      }
    }
  });
  std::copy(row_start.begin(), row_start.end(), out.outerIndexPtr());
  return out;
}

// out = p^T v over the rows of p in order: serial, so that each sum has one order whatever the
// thread count; P^T is not stored (at 10^6 particles it would be 50 MB while the solve runs).
void restrict_residual(const RowMatrix& p, const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  out = Eigen::VectorXd::Zero(p.cols());
  for (int row = 0; row < p.rows(); ++row)
    if (const double value = v[row]; value != 0)
      for (RowMatrix::InnerIterator it(p, row); it; ++it) out[it.col()] += it.value() * value;
}

}  // namespace

void AggregationHierarchy::colour_nodes(Level& level, const AggregateNodes& nodes) {
  // The widest coupling on this level's lattice: nodes further apart than it share no entry, so
  // the nodes of one colour (i mod s, j mod s, and k mod s on the cubic lattice), s = reach + 1, can
  // be relaxed at once.
  level.dofs_per_node = nodes.dofs_per_node();
  const int dofs = level.dofs_per_node;
  const bool cubic = nodes.dimension == 3;
  int reach = 0;
  for (int row = 0; row < level.a.rows(); ++row)
    for (RowMatrix::InnerIterator it(level.a, row); it; ++it) {
      const std::size_t m = std::size_t(row / dofs), k = std::size_t(it.col() / dofs);
      reach = std::max({reach, std::abs(nodes.i[m] - nodes.i[k]), std::abs(nodes.j[m] - nodes.j[k]),
                        cubic ? std::abs(nodes.k[m] - nodes.k[k]) : 0});
    }
  // The parts of one block share its lattice position, so each part has colours of its own.
  const int s = reach + 1, per_part = cubic ? s * s * s : s * s;
  const auto colour = [s, per_part, cubic, &nodes](std::size_t k) {
    const int i = nodes.i[k], j = nodes.j[k], kk = cubic ? nodes.k[k] : 0;
    return nodes.part[k] * per_part + ((kk % s + s) % s) * s * s + ((j % s + s) % s) * s + ((i % s + s) % s);
  };
  level.colour_start.assign(std::size_t(nodes.parts() * per_part) + 1, 0);
  for (std::size_t k = 0; k < nodes.size(); ++k) ++level.colour_start[std::size_t(colour(k)) + 1];
  for (std::size_t c = 0; c + 1 < level.colour_start.size(); ++c)
    level.colour_start[c + 1] += level.colour_start[c];
  level.colour_nodes.resize(nodes.size());
  std::vector<std::uint32_t> next(level.colour_start.begin(), level.colour_start.end() - 1);
  for (std::size_t k = 0; k < nodes.size(); ++k)
    level.colour_nodes[next[std::size_t(colour(k))]++] = std::uint32_t(k);
}

void AggregationHierarchy::gauss_seidel(const Level& level, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                                        bool forward) {
  const RowMatrix& a = level.a;
  const auto relax = [&](int row) {
    if (level.inverse_diagonal[row] == 0) return;
    double s = b[row];
    for (RowMatrix::InnerIterator it(a, row); it; ++it)
      if (it.col() != row) s -= it.value() * x[it.col()];
    x[row] = s * level.inverse_diagonal[row];
  };
  const std::size_t colours = level.colour_start.size() - 1;
  for (std::size_t step = 0; step < colours; ++step) {
    const std::size_t c = forward ? step : colours - 1 - step;
    const std::size_t first = level.colour_start[c], count = level.colour_start[c + 1] - first;
    for_each_chunk(count, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const int node = int(level.colour_nodes[first + k]), dofs = level.dofs_per_node;
        for (int d = 0; d < dofs; ++d) relax(dofs * node + (forward ? d : dofs - 1 - d));
      }
    });
  }
}

bool AggregationHierarchy::build(RowMatrix&& a, AggregateNodes nodes, bool symmetric,
                                 const HierarchySettings& settings) {
  levels_.clear();
  // Reserved: a Level's sparse matrices have no noexcept move, so a growing vector would copy
  // them all (at 10^6 particles, 220 MB at the peak of the solve).
  levels_.reserve(std::size_t(std::max(1, settings.max_levels)));
  levels_.emplace_back();
  levels_.back().a.swap(a);  // Eigen's move assignment of a sparse matrix copies it
  const auto direct_below = [&] {
    return levels_.size() == 1 ? std::max(settings.coarsest_dofs, settings.first_level_direct_dofs)
                               : settings.coarsest_dofs;
  };
  while (std::size_t(levels_.back().a.rows()) > direct_below() && int(levels_.size()) < settings.max_levels) {
    Level& fine = levels_.back();
    // The next level's nodes: aggregates of factor x factor nodes of this one, of the coupled
    // nodes only, split into the parts joined through the material.
    const bool cubic = nodes.dimension == 3;
    const std::vector<bool> coupled = coupled_nodes(fine.a, nodes.dofs_per_node());
    LatticeAggregates blocks = group_into_aggregates(
        nodes.size(), settings.factor,
        [&](std::size_t k) {
          return LatticePoint{nodes.i[k],
                              nodes.j[k],
                              nodes.x[k],
                              nodes.y[k],
                              nodes.weight[k],
                              bool(coupled[k]),
                              cubic ? nodes.k[k] : 0,
                              cubic ? nodes.z[k] : 0.0};
        },
        [&](std::size_t k, auto&& joined) {
          for (std::uint32_t e = nodes.adjacent_start[k]; e < nodes.adjacent_start[k + 1]; ++e)
            joined(std::size_t(nodes.adjacent[e]));
        },
        nodes.dimension);
    const std::vector<std::int32_t>& aggregate_of = blocks.aggregate_of;
    AggregateNodes& next = blocks.nodes;
    // No coarsening left (every node its own aggregate): this level is the coarsest.
    if (next.size() == 0 || 2 * next.size() > nodes.size()) break;
    fine.inverse_diagonal = inverse_diagonal(fine.a);
    colour_nodes(fine, nodes);
    {  // T and the smoothing step go before the Galerkin product: the largest of the build's
       // temporaries, at 10^6 particles 27 MB each.
      const RowMatrix t = tentative_prolongator(nodes, next, aggregate_of);
      const double lambda = largest_eigenvalue(fine.a, fine.inverse_diagonal);
      const double omega = lambda > 0 ? 4.0 / (3.0 * lambda) : 0.0;
      RowMatrix smoothing = product(fine.a, t);
      for (int row = 0; row < smoothing.rows(); ++row)
        for (RowMatrix::InnerIterator it(smoothing, row); it; ++it)
          it.valueRef() *= omega * fine.inverse_diagonal[row];
      fine.prolongator = t - smoothing;
    }
    fine.prolongator.makeCompressed();
    // The restrictor P^T only for the Galerkin product: the cycle restricts with P's rows.
    RowMatrix coarse = product(RowMatrix(fine.prolongator.transpose()), product(fine.a, fine.prolongator));
    if (symmetric) coarse = RowMatrix(0.5 * (coarse + RowMatrix(coarse.transpose())));
    coarse.makeCompressed();
    nodes = std::move(next);
    levels_.emplace_back();
    levels_.back().a.swap(coarse);
  }
  // Coarse rows left empty (a mode with no stiffness below it) become identity, so that the
  // factorisation stays regular.
  RowMatrix& last = levels_.back().a;
  std::vector<bool> has_diagonal(std::size_t(last.rows()), false);
  for (int row = 0; row < last.rows(); ++row)
    for (RowMatrix::InnerIterator it(last, row); it; ++it)
      if (it.col() == row && it.value() != 0) has_diagonal[std::size_t(row)] = true;
  for (int row = 0; row < last.rows(); ++row)
    if (!has_diagonal[std::size_t(row)]) last.coeffRef(row, row) = 1;
  last.makeCompressed();
  return coarsest_.factor(SparseTransposed(last.transpose()), symmetric);
}

void AggregationHierarchy::cycle(std::size_t level, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  if (level + 1 == levels_.size()) {
    coarsest_.solve(b, x);
    return;
  }
  const Level& l = levels_[level];
  x = Eigen::VectorXd::Zero(b.size());
  gauss_seidel(l, b, x, true);
  Eigen::VectorXd ax, coarse_b, coarse_x, correction;
  multiply(l.a, x, ax);
  restrict_residual(l.prolongator, b - ax, coarse_b);
  cycle(level + 1, coarse_b, coarse_x);
  multiply(l.prolongator, coarse_x, correction);
  x += correction;
  gauss_seidel(l, b, x, false);
}

void AggregationHierarchy::apply(const Eigen::VectorXd& b, Eigen::VectorXd& x) const { cycle(0, b, x); }

double AggregationHierarchy::operator_complexity() const {
  double total = 0;
  for (const Level& l : levels_) total += double(l.a.nonZeros());
  return levels_.empty() ? 0 : total / double(levels_.front().a.nonZeros());
}

}  // namespace mpstopo
