#include "engine/optimize/topology_change.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "engine/model/force_evaluator.h"
#include "engine/model/lattice_body.h"
#include "kernels/bond_model_3d.h"

namespace mpstopo {
namespace {

template <class B>
bool row_major(const B& body, const std::vector<bool>& keep) {
  bool first = true;
  LatticeCell last;
  for (std::size_t q = 0; q < body.size(); ++q) {
    if (!keep[q]) continue;
    const LatticeCell c = cell_of(body, q);
    if (!first && !(last < c)) return false;
    last = c;
    first = false;
  }
  return true;
}

// Where q's rigid motion carries a point at `offset` (m) from q's reference centre: q's
// displacement plus (R - I) offset, R the rotation of q's state (the angle theta on the square
// lattice; on the cubic one the rotation vector's unit quaternion (w, v) by the kernels' own
// exponential map, R d - d = 2 w (v x d) + 2 v x (v x d)).
template <std::size_t Columns, int Dimension>
std::array<double, Dimension> rigidly_carried(const std::array<double, Columns>& state_q,
                                              const std::array<double, Dimension>& offset) {
  std::array<double, Dimension> u;
  if constexpr (Dimension == 2) {
    const double c = std::cos(state_q[2]), s = std::sin(state_q[2]);
    u[0] = state_q[0] + (c - 1) * offset[0] - s * offset[1];
    u[1] = state_q[1] + s * offset[0] + (c - 1) * offset[1];
  } else {
    const auto q = kernels::quaternion_of(state_q[3], state_q[4], state_q[5]);
    const auto cross = [](const std::array<double, 3>& x, const std::array<double, 3>& y) {
      return std::array<double, 3>{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                                   x[0] * y[1] - x[1] * y[0]};
    };
    const std::array<double, 3> v{q.x, q.y, q.z};
    const std::array<double, 3> vd = cross(v, offset), vvd = cross(v, vd);
    for (std::size_t d = 0; d < 3; ++d) u[d] = state_q[d] + 2 * (q.w * vd[d] + vvd[d]);
  }
  return u;
}

}  // namespace

template <class B>
TopologyChange change_topology(B& body, const std::vector<bool>& keep, std::vector<LatticeCell> born,
                               BirthStart start) {
  using L = Lattice<B>;
  auto& p = body.particles;
  const std::size_t old_n = body.size();
  if (keep.size() != old_n) throw std::invalid_argument("change_topology: keep has the wrong size");
  std::sort(born.begin(), born.end());
  for (const LatticeCell& c : born)
    if (find_cell(body, c) >= 0) throw std::invalid_argument("change_topology: a birth at an occupied cell");

  // The new order: source[n] is the old index of new particle n, or -1 for a born one.
  std::vector<std::int64_t> source;
  source.reserve(old_n + born.size());
  std::vector<LatticeCell> born_order;  // the cell of each born particle, in new order
  if (row_major(body, keep)) {
    std::size_t b = 0;
    for (std::size_t q = 0; q < old_n; ++q) {
      if (!keep[q]) continue;
      const LatticeCell c = cell_of(body, q);
      for (; b < born.size() && born[b] < c; ++b) source.push_back(-1), born_order.push_back(born[b]);
      source.push_back(std::int64_t(q));
    }
    for (; b < born.size(); ++b) source.push_back(-1), born_order.push_back(born[b]);
  } else {
    for (std::size_t q = 0; q < old_n; ++q)
      if (keep[q]) source.push_back(std::int64_t(q));
    for (const LatticeCell& c : born) source.push_back(-1), born_order.push_back(c);
  }
  const std::size_t n = source.size();
  TopologyChange change;
  change.old_to_new.assign(old_n, -1);
  for (std::size_t k = 0; k < n; ++k)
    if (source[k] >= 0)
      change.old_to_new[std::size_t(source[k])] = std::int32_t(k);
    else
      change.born.push_back(k);

  // Every column, through the one visitor: survivors copied, born particles zero.
  p.for_each_column([&](auto& column) {
    std::remove_reference_t<decltype(column)> moved(n);
    for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k)
        if (source[k] >= 0) moved[k] = column[std::size_t(source[k])];
    });
    column.swap(moved);
  });
  for (std::size_t b = 0; b < change.born.size(); ++b) L::place(p, change.born[b], born_order[b]);
  if constexpr (L::dimension == 3)
    for (const std::size_t b : change.born) p.qw[b] = 1;  // at rest: the identity rotation

  // Bonds: renumber the survivors', look the empty slots up in the new lattice index.
  using Table = std::remove_reference_t<decltype(body.bonds)>;
  const Table old = body.bonds;
  L::build_index(p, body.index, body.stencil().reach());
  Table& bonds = body.bonds;
  bonds.stride = n;
  bonds.neighbour.assign(std::size_t(bonds.slots) * n, 0);
  bonds.pair_factor.assign(std::size_t(bonds.slots) * n, 0.0f);
  for (int k = 0; k < bonds.slots; ++k) {
    const LatticeOffset o = body.stencil().offset(k);
    for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
      for (std::size_t q = begin; q < end; ++q) {
        std::int32_t to = -1;
        const std::int64_t was = source[q];
        if (was >= 0 && old.has(k, std::size_t(was)))
          to = change.old_to_new[std::size_t(old.at(k, std::size_t(was)))];
        else
          to = find_cell(body, {p.i[q] + o.di, p.j[q] + o.dj,
                                cell_of(body, q).k + o.dk});  // empty before, or born itself
        const std::size_t at = std::size_t(k) * n + q;
        bonds.neighbour[at] = to >= 0 ? to : std::int32_t(q);
        bonds.pair_factor[at] = to >= 0 ? 1.0f : 0.0f;
      }
    });
  }
  body.update_surface_correction();

  // Born particles start from the mean state of their bonded neighbours that have one: first the
  // survivors', then, pass by pass, those born next to them, so that a cluster of births is
  // filled from its rim inwards. (A born particle left at zero inside a displaced body is a
  // strain of order displacement / l0 there: under finite kinematics a warm start then fails
  // and the solve restarts from the reference, measured at 30 s a stage at 320 x 200.) Each pass
  // reads only what earlier passes set: the result does not depend on the order of the births.
  std::vector<char> has_state(n, 1);
  for (std::size_t b : change.born) has_state[b] = 0;
  std::vector<std::size_t> pending = change.born;
  constexpr int columns = L::state_columns;
  while (!pending.empty()) {
    std::vector<std::size_t> still;
    std::vector<std::array<double, columns>> value;
    std::vector<std::size_t> set;
    for (std::size_t b : pending) {
      std::array<double, columns> sum{};
      int count = 0;
      for (int k = 0; k < bonds.slots; ++k) {
        if (!bonds.has(k, b)) continue;
        const std::size_t q = std::size_t(bonds.at(k, b));
        if (!has_state[q]) continue;
        std::array<double, columns> state_q;
        int c = 0;
        L::for_each_state_column(p, [&](auto& column) { state_q[std::size_t(c++)] = column[q]; });
        if (start == BirthStart::rigid) {
          // b sits at -offset(k) from q, offset(k) the bond's lattice offset from b to q.
          const LatticeOffset o = body.stencil().offset(k);
          std::array<double, L::dimension> from_q;
          from_q[0] = -o.di * body.spacing(), from_q[1] = -o.dj * body.spacing();
          if constexpr (L::dimension == 3) from_q[2] = -o.dk * body.spacing();
          const auto carried = rigidly_carried<columns, L::dimension>(state_q, from_q);
          for (int d = 0; d < L::dimension; ++d) state_q[std::size_t(d)] = carried[std::size_t(d)];
        }
        for (int d = 0; d < columns; ++d) sum[std::size_t(d)] += state_q[std::size_t(d)];
        ++count;
      }
      if (count > 0) {
        for (double& v : sum) v /= count;
        set.push_back(b), value.push_back(sum);
      } else {
        still.push_back(b);
      }
    }
    if (set.empty()) break;  // a cluster bonded to nothing with a state: it stays at rest
    for (std::size_t k = 0; k < set.size(); ++k) {
      int c = 0;
      L::for_each_state_column(p, [&](auto& column) {
        using Value = std::remove_reference_t<decltype(column[0])>;
        column[set[k]] = Value(value[k][std::size_t(c++)]);
      });
      has_state[set[k]] = 1;
    }
    pending.swap(still);
  }
  return change;
}

template TopologyChange change_topology(Body<float, 2>&, const std::vector<bool>&, std::vector<LatticeCell>,
                                        BirthStart);
template TopologyChange change_topology(Body<double, 2>&, const std::vector<bool>&, std::vector<LatticeCell>,
                                        BirthStart);
template TopologyChange change_topology(Body<float, 3>&, const std::vector<bool>&, std::vector<LatticeCell>,
                                        BirthStart);
template TopologyChange change_topology(Body<double, 3>&, const std::vector<bool>&, std::vector<LatticeCell>,
                                        BirthStart);

}  // namespace mpstopo
