#include "engine/model/tangent.h"

#include <algorithm>
#include <array>

#include "engine/model/chunk_rows.h"
#include "engine/model/dual.h"
#include "engine/model/force_evaluator.h"
#include "kernels/bond_model.h"
#include "kernels/bond_model_3d.h"

namespace mpstopo {

namespace {

using Slot = kernels::SlotConstants<double>;

// A particle's unknown as a dual number: the variable `index` of T, or a constant (index < 0).
template <class T>
T dual_value(double value, int index) {
  return index >= 0 ? T::variable(value, index) : T(value);
}

// What the tangent needs of a lattice: its unknowns, a particle's state as dual numbers, a bond's
// kinematics from two states, and the rows of a bond's force.
template <int Dimension>
struct TangentLattice;

// (ux, uy, theta); finite kinematics rotates by sin(theta / 2) and 1 - cos(theta / 2).
template <>
struct TangentLattice<2> {
  static constexpr int unknowns = 3;
  template <class T>
  struct State {
    T ux, uy, theta, half_sin, half_vers;
  };
  template <class T>
  using Force = kernels::BondForce<T>;

  // Particle q's unknowns as the variables first .. first + 2 of T, or constants (first < 0).
  template <class T, Kinematics K, class Real>
  static State<T> state(const kernels::StateView<Real>& p, std::size_t q, int first) {
    State<T> s;
    s.ux = dual_value<T>(double(p.ux[q]), first);
    s.uy = dual_value<T>(double(p.uy[q]), first < 0 ? -1 : first + 1);
    s.theta = dual_value<T>(double(p.theta[q]), first < 0 ? -1 : first + 2);
    if constexpr (K == Kinematics::finite) {
      s.half_sin = sin(0.5 * s.theta);
      const T quarter = sin(0.25 * s.theta);
      s.half_vers = 2.0 * quarter * quarter;
    }
    return s;
  }
  template <Kinematics K, class T>
  static kernels::BondKinematics<T> bond(const Slot& c, const State<T>& i, const State<T>& j) {
    const T dux = j.ux - i.ux, duy = j.uy - i.uy;
    if constexpr (K == Kinematics::finite)
      return kernels::finite_bond(c.r0x, c.r0y, dux, duy, i.half_sin, i.half_vers, j.half_sin, j.half_vers);
    else
      return kernels::small_bond(c.r0x, c.r0y, c.len0_2, dux, duy, 0.5 * (i.theta + j.theta));
  }
  template <class T>
  static std::array<const T*, 3> rows(const Force<T>& f) {
    return {&f.x, &f.y, &f.torque};
  }
  template <class T>
  static std::array<double, 2> bond_vector(const kernels::BondKinematics<T>& b) {
    return {b.rx.v, b.ry.v};
  }
};

// (ux, uy, uz, tx, ty, tz), t the rotation vector; finite kinematics rotates by its quaternion.
template <>
struct TangentLattice<3> {
  static constexpr int unknowns = 6;
  template <class T>
  struct State {
    T u[3], t[3];
    kernels::Quaternion<T> q;
  };
  template <class T>
  using Force = kernels::BondForce3<T>;

  template <class T, Kinematics K, class Real>
  static State<T> state(const kernels::StateView3<Real>& p, std::size_t q, int first) {
    State<T> s;
    const Real* u[3] = {p.ux, p.uy, p.uz};
    const Real* t[3] = {p.tx, p.ty, p.tz};
    for (int a = 0; a < 3; ++a) {
      s.u[a] = dual_value<T>(double(u[a][q]), first < 0 ? -1 : first + a);
      s.t[a] = dual_value<T>(double(t[a][q]), first < 0 ? -1 : first + 3 + a);
    }
    if constexpr (K == Kinematics::finite) s.q = kernels::quaternion_of(s.t[0], s.t[1], s.t[2]);
    return s;
  }
  template <Kinematics K, class T>
  static kernels::BondKinematics3<T> bond(const Slot& c, const State<T>& i, const State<T>& j) {
    const T dux = j.u[0] - i.u[0], duy = j.u[1] - i.u[1], duz = j.u[2] - i.u[2];
    if constexpr (K == Kinematics::finite)
      return kernels::finite_bond(c.r0x, c.r0y, c.r0z, dux, duy, duz, i.q, j.q);
    else
      return kernels::small_bond(c.r0x, c.r0y, c.r0z, c.len0_2, dux, duy, duz, 0.5 * (i.t[0] + j.t[0]),
                                 0.5 * (i.t[1] + j.t[1]), 0.5 * (i.t[2] + j.t[2]));
  }
  template <class T>
  static std::array<const T*, 6> rows(const Force<T>& f) {
    return {&f.x, &f.y, &f.z, &f.tx, &f.ty, &f.tz};
  }
  template <class T>
  static std::array<double, 3> bond_vector(const kernels::BondKinematics3<T>& b) {
    return {b.rx.v, b.ry.v, b.rz.v};
  }
};

// The strain of (7) that sigma_m sums, of a bond's kinematics of either lattice.
template <Kinematics K, class B>
auto dual_strain(const B& b, const Slot& c) {
  if constexpr (K == Kinematics::finite)
    return kernels::stretch_times_length(b) * kernels::inverse_sqrt(b.len2) * c.inv_len0;
  else
    return kernels::stretch_times_length(b) * c.inv_len0_2;
}

// d sigma_m_i / d q of every particle: the part from its own unknowns and from each slot's
// neighbour, grad[(slots + 1) n p + n s + dof] (n unknowns, s = 0 itself, k + 1 slot k).
struct SigmaGradient {
  std::vector<double> value;  // sigma_m_i
  std::vector<double> grad;
};

template <Kinematics K, class Real, int Dim>
SigmaGradient sigma_gradients(const Body<Real, Dim>& body, const StateViewOf<Real, Dim>& p,
                              const std::vector<Slot>& slots) {
  using L = TangentLattice<Dim>;
  constexpr int n = L::unknowns;
  using D = Dual<2 * n>;  // derivatives with respect to q_i (0 .. n - 1) and q_j (n .. 2 n - 1)
  const int slot_count = body.stencil().size();
  const std::size_t width = std::size_t(n) * std::size_t(slot_count + 1);
  SigmaGradient out;
  out.value.assign(body.size(), 0);
  out.grad.assign(body.size() * width, 0);
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const auto si = L::template state<D, K>(p, i, 0);
      double* g = &out.grad[i * width];
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const auto sj = L::template state<D, K>(p, std::size_t(body.bonds.at(k, i)), n);
        const D term = c.strain_weight * dual_strain<K>(L::template bond<K>(c, si, sj), c);
        out.value[i] += term.v;
        for (int dof = 0; dof < n; ++dof) {
          g[dof] += term.d[std::size_t(dof)];
          g[n * (k + 1) + dof] += term.d[std::size_t(n + dof)];
        }
      }
    }
  });
  return out;
}

template <Kinematics K, class Real, int Dim>
SparseTransposed assemble(const Body<Real, Dim>& body, const StateViewOf<Real, Dim>& p,
                          const DofMap<Dim>& dofs) {
  using L = TangentLattice<Dim>;
  constexpr int n = L::unknowns;
  using D = Dual<2 * n>;
  using Block = std::array<double, std::size_t(n * n)>;  // [n row + col]
  const auto& stencil = body.stencil();
  const int slot_count = stencil.size();
  const auto slots = make_slot_constants<double>(stencil, body.material(), body.spacing());
  const SigmaGradient sigma = sigma_gradients<K>(body, p, slots);
  const std::size_t width = std::size_t(n) * std::size_t(slot_count + 1);

  // Local grid of blocks by lattice offset from the row particle: two bonds reach 2R.
  const int reach = 2 * stencil.reach();
  const int side = 2 * reach + 1;
  const auto cell = [&](const LatticeOffset& o) {
    return std::size_t(((o.dk + reach) * side + (o.dj + reach)) * side + (o.di + reach)) -
           (Dim == 2 ? std::size_t(reach * side * side) : 0);
  };
  const auto sum = [](const LatticeOffset& a, const LatticeOffset& b) {
    return LatticeOffset{a.di + b.di, a.dj + b.dj, a.dk + b.dk};
  };

  const std::size_t count = body.size();
  std::vector<ChunkRows> chunks((count + parallel_chunk - 1) / parallel_chunk);
  for_each_chunk(count, [&](std::size_t begin, std::size_t end) {
    ChunkRows& out = chunks[begin / parallel_chunk];
    std::vector<Block> block(std::size_t(Dim == 3 ? side * side * side : side * side));
    std::vector<char> touched(block.size());
    std::vector<std::pair<std::int32_t, std::size_t>> used;  // (particle, cell)
    for (std::size_t i = begin; i < end; ++i) {
      std::fill(touched.begin(), touched.end(), 0);
      used.clear();
      const auto touch = [&](const LatticeOffset& o, std::int32_t particle) -> Block& {
        const std::size_t c = cell(o);
        if (!touched[c]) {
          touched[c] = 1;
          block[c].fill(0);
          used.push_back({particle, c});
        }
        return block[c];
      };
      // K = -dF/dq: every derivative enters with a minus sign.
      const auto add_row = [](Block& b, int row, const double* d, double scale) {
        constexpr int size = TangentLattice<Dim>::unknowns;
        for (int col = 0; col < size; ++col) b[std::size_t(size * row + col)] -= scale * d[col];
      };
      const LatticeOffset self{};
      touch(self, std::int32_t(i));
      const auto si = L::template state<D, K>(p, i, 0);
      const double p_i = sigma.value[i];
      double v_sum[Dim] = {};
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const LatticeOffset ok = stencil.offset(k);
        const auto sj = L::template state<D, K>(p, j, n);
        const auto b = L::template bond<K>(c, si, sj);
        const double kd =
            double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * c.dev_stiffness;
        // The hydrostatic force per unit (p_i + p_j), per r.
        const D h = c.hydro_weight * kernels::inverse(b.len2);
        typename L::template Force<D> f;
        kernels::add_bond_force(b, D(kd), (p_i + sigma.value[j]) * h, f);
        const auto rows = L::rows(f);
        Block& own = touch(self, std::int32_t(i));
        for (int row = 0; row < n; ++row) add_row(own, row, rows[std::size_t(row)]->d.data(), 1);
        Block& other = touch(ok, std::int32_t(j));
        for (int row = 0; row < n; ++row) add_row(other, row, rows[std::size_t(row)]->d.data() + n, 1);
        // Through sigma_m_j: h r (x) d sigma_m_j / dq over j and j's neighbours.
        const auto r = L::bond_vector(b);
        double v[Dim];
        for (int a = 0; a < Dim; ++a) v[a] = h.v * r[std::size_t(a)], v_sum[a] += v[a];
        const double* gj = &sigma.grad[j * width];
        Block& jj = touch(ok, std::int32_t(j));
        for (int a = 0; a < Dim; ++a) add_row(jj, a, gj, v[a]);
        for (int l = 0; l < slot_count; ++l) {
          if (!body.bonds.has(l, j)) continue;
          Block& m = touch(sum(ok, stencil.offset(l)), body.bonds.at(l, j));
          for (int a = 0; a < Dim; ++a) add_row(m, a, gj + n * (l + 1), v[a]);
        }
      }
      // Through sigma_m_i: (sum_j h r) (x) d sigma_m_i / dq over i and its neighbours.
      const double* gi = &sigma.grad[i * width];
      for (int a = 0; a < Dim; ++a) add_row(touch(self, std::int32_t(i)), a, gi, v_sum[a]);
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        Block& m = touch(stencil.offset(k), body.bonds.at(k, i));
        for (int a = 0; a < Dim; ++a) add_row(m, a, gi + n * (k + 1), v_sum[a]);
      }
      // The free rows of particle i, columns in equation order.
      std::sort(used.begin(), used.end());
      for (int row = 0; row < n; ++row) {
        if (dofs.at(i, row) < 0) continue;
        int length = 0;
        for (const auto& [particle, c] : used)
          for (int col = 0; col < n; ++col) {
            const int eq = dofs.at(std::size_t(particle), col);
            if (eq < 0) continue;
            out.columns.push_back(eq);
            out.values.push_back(block[c][std::size_t(n * row + col)]);
            ++length;
          }
        out.row_length.push_back(length);
      }
    }
  });

  return join_chunk_rows(chunks, dofs.count);
}

// The diagonal blocks with duals of particle i's own unknowns alone (its neighbours' are
// constants), in one pass over its bonds: sigma_m of every particle first, as values; then
// sigma_m_i as a dual, and each neighbour's sigma_m_j as its value with the dependence on q_i
// through the one bond j -> i.
template <Kinematics K, class Real, int Dim>
void diagonal_blocks(const Body<Real, Dim>& body, const StateViewOf<Real, Dim>& p,
                     const std::function<void(std::size_t, const double*)>& sink) {
  using L = TangentLattice<Dim>;
  constexpr int n = L::unknowns;
  using T = Dual<n>;
  const auto& stencil = body.stencil();
  const int slot_count = stencil.size();
  const auto slots = make_slot_constants<double>(stencil, body.material(), body.spacing());
  std::vector<double> sigma(body.size(), 0);
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const auto si = L::template state<T, K>(p, i, -1);
      for (int k = 0; k < slot_count; ++k)
        if (body.bonds.has(k, i)) {
          const Slot& c = slots[std::size_t(k)];
          const auto sj = L::template state<T, K>(p, std::size_t(body.bonds.at(k, i)), -1);
          sigma[i] += (c.strain_weight * dual_strain<K>(L::template bond<K>(c, si, sj), c)).v;
        }
    }
  });
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const auto si = L::template state<T, K>(p, i, 0);
      T sigma_i = 0.0;
      for (int k = 0; k < slot_count; ++k)
        if (body.bonds.has(k, i)) {
          const Slot& c = slots[std::size_t(k)];
          const auto sj = L::template state<T, K>(p, std::size_t(body.bonds.at(k, i)), -1);
          sigma_i += c.strain_weight * dual_strain<K>(L::template bond<K>(c, si, sj), c);
        }
      typename L::template Force<T> f;
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const auto sj = L::template state<T, K>(p, j, -1);
        const Slot& back = slots[std::size_t(stencil.opposite(k))];
        const T through_i = back.strain_weight * dual_strain<K>(L::template bond<K>(back, sj, si), back);
        const T sigma_j = through_i + (sigma[j] - through_i.v);
        const auto b = L::template bond<K>(c, si, sj);
        const double kd =
            double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * c.dev_stiffness;
        kernels::add_bond_force(b, T(kd), (sigma_i + sigma_j) * (c.hydro_weight * kernels::inverse(b.len2)),
                                f);
      }
      const auto rows = L::rows(f);
      double block[n * n];
      for (int r = 0; r < n; ++r)
        for (int col = 0; col < n; ++col)
          block[n * r + col] = -rows[std::size_t(r)]->d[std::size_t(col)];  // K = -dF/dq
      sink(i, block);
    }
  });
}

}  // namespace

template <class Real, int Dimension>
void tangent_diagonal_blocks(const Body<Real, Dimension>& body, Kinematics kinematics,
                             const std::function<void(std::size_t, const double*)>& sink,
                             const std::type_identity_t<StateViewOf<Real, Dimension>>* state) {
  const StateViewOf<Real, Dimension> at = state ? *state : body.state_view();
  kinematics == Kinematics::finite ? diagonal_blocks<Kinematics::finite>(body, at, sink)
                                   : diagonal_blocks<Kinematics::small>(body, at, sink);
}

template <class Real, int Dimension>
SparseTransposed assemble_tangent(const Body<Real, Dimension>& body, Kinematics kinematics,
                                  const DofMap<Dimension>& dofs,
                                  const std::type_identity_t<StateViewOf<Real, Dimension>>* state) {
  const StateViewOf<Real, Dimension> at = state ? *state : body.state_view();
  return kinematics == Kinematics::finite ? assemble<Kinematics::finite>(body, at, dofs)
                                          : assemble<Kinematics::small>(body, at, dofs);
}

#define MPSTOPO_TANGENT(Real, Dimension)                                                                     \
  template SparseTransposed assemble_tangent(const Body<Real, Dimension>&, Kinematics,                       \
                                             const DofMap<Dimension>&, const StateViewOf<Real, Dimension>*); \
  template void tangent_diagonal_blocks(const Body<Real, Dimension>&, Kinematics,                            \
                                        const std::function<void(std::size_t, const double*)>&,              \
                                        const StateViewOf<Real, Dimension>*);
MPSTOPO_TANGENT(float, 2)
MPSTOPO_TANGENT(double, 2)
MPSTOPO_TANGENT(float, 3)
MPSTOPO_TANGENT(double, 3)
#undef MPSTOPO_TANGENT

}  // namespace mpstopo
