#include "engine/model/tangent_3d.h"

#include <algorithm>
#include <array>

#include "engine/model/chunk_rows.h"
#include "engine/model/dual.h"
#include "engine/model/force_evaluator.h"
#include "kernels/bond_model_3d.h"

namespace mpstopo {

namespace {

using D = Dual<12>;  // derivatives with respect to q_i (0-5) and q_j (6-11)
using Slot = kernels::SlotConstants<double>;

struct LocalState {
  D u[3], t[3];
  kernels::Quaternion<D> q;
};

template <Kinematics K, class Real>
LocalState local_state(const Particles<Real, 3>& p, std::size_t n, int first) {
  LocalState s;
  const Real* u[3] = {p.ux.data(), p.uy.data(), p.uz.data()};
  const Real* t[3] = {p.tx.data(), p.ty.data(), p.tz.data()};
  for (int a = 0; a < 3; ++a) {
    s.u[a] = D::variable(double(u[a][n]), first + a);
    s.t[a] = D::variable(double(t[a][n]), first + 3 + a);
  }
  if constexpr (K == Kinematics::finite) s.q = kernels::quaternion_of(s.t[0], s.t[1], s.t[2]);
  return s;
}

template <Kinematics K>
kernels::BondKinematics3<D> dual_bond(const Slot& c, const LocalState& i, const LocalState& j) {
  const D dux = j.u[0] - i.u[0], duy = j.u[1] - i.u[1], duz = j.u[2] - i.u[2];
  if constexpr (K == Kinematics::finite) {
    return kernels::finite_bond(c.r0x, c.r0y, c.r0z, dux, duy, duz, i.q, j.q);
  } else {
    return kernels::small_bond(c.r0x, c.r0y, c.r0z, c.len0_2, dux, duy, duz, 0.5 * (i.t[0] + j.t[0]),
                               0.5 * (i.t[1] + j.t[1]), 0.5 * (i.t[2] + j.t[2]));
  }
}

template <Kinematics K>
D dual_strain(const kernels::BondKinematics3<D>& b, const Slot& c) {
  if constexpr (K == Kinematics::finite)
    return kernels::stretch_times_length(b) * kernels::inverse_sqrt(b.len2) * c.inv_len0;
  else
    return kernels::stretch_times_length(b) * c.inv_len0_2;
}

// sigma_m of every particle and its derivative with respect to its own unknowns and each slot
// neighbour's: grad[(slots + 1) 6 p + 6 s + dof], s = 0 itself, k + 1 slot k.
struct SigmaGradient {
  std::vector<double> value, grad;
};

template <Kinematics K, class Real>
SigmaGradient sigma_gradients(const Body<Real, 3>& body, const std::vector<Slot>& slots) {
  const int slot_count = body.stencil().size();
  const std::size_t width = 6 * std::size_t(slot_count + 1);
  SigmaGradient out;
  out.value.assign(body.size(), 0);
  out.grad.assign(body.size() * width, 0);
  const auto& p = body.particles;
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const LocalState si = local_state<K>(p, i, 0);
      double* g = &out.grad[i * width];
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const LocalState sj = local_state<K>(p, std::size_t(body.bonds.at(k, i)), 6);
        const D term = c.strain_weight * dual_strain<K>(dual_bond<K>(c, si, sj), c);
        out.value[i] += term.v;
        for (int dof = 0; dof < 6; ++dof) {
          g[dof] += term.d[std::size_t(dof)];
          g[6 * (k + 1) + dof] += term.d[std::size_t(6 + dof)];
        }
      }
    }
  });
  return out;
}

using Block = std::array<double, 36>;  // [6 row + col]

template <Kinematics K, class Real>
SparseTransposed assemble(const Body<Real, 3>& body, const DofMap<3>& dofs) {
  const auto& stencil = body.stencil();
  const int slot_count = stencil.size();
  const auto slots = make_slot_constants<double>(stencil, body.material(), body.spacing());
  const SigmaGradient sigma = sigma_gradients<K>(body, slots);
  const std::size_t width = 6 * std::size_t(slot_count + 1);
  const auto& p = body.particles;

  // Local grid of 6 x 6 blocks by lattice offset from the row particle: two bonds reach 2R.
  const int reach = 2 * stencil.reach();
  const int side = 2 * reach + 1;
  const auto cell = [&](const LatticeOffset& o) {
    return std::size_t(((o.dk + reach) * side + (o.dj + reach)) * side + (o.di + reach));
  };
  const auto sum = [](const LatticeOffset& a, const LatticeOffset& b) {
    return LatticeOffset{a.di + b.di, a.dj + b.dj, a.dk + b.dk};
  };

  const std::size_t n = body.size();
  std::vector<ChunkRows> chunks((n + parallel_chunk - 1) / parallel_chunk);
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    ChunkRows& out = chunks[begin / parallel_chunk];
    std::vector<Block> block(std::size_t(side * side * side));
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
        for (int col = 0; col < 6; ++col) b[std::size_t(6 * row + col)] -= scale * d[col];
      };
      const LatticeOffset self{};
      touch(self, std::int32_t(i));
      const LocalState si = local_state<K>(p, i, 0);
      const double p_i = sigma.value[i];
      double v_sum[3] = {0, 0, 0};
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const LatticeOffset ok = stencil.offset(k);
        const LocalState sj = local_state<K>(p, j, 6);
        const auto b = dual_bond<K>(c, si, sj);
        const double kd =
            double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * c.dev_stiffness;
        const D h = c.hydro_weight * kernels::inverse(b.len2);
        kernels::BondForce3<D> f;
        kernels::add_bond_force(b, D(kd), (p_i + sigma.value[j]) * h, f);
        const D* rows[6] = {&f.x, &f.y, &f.z, &f.tx, &f.ty, &f.tz};
        Block& own = touch(self, std::int32_t(i));
        for (int row = 0; row < 6; ++row) add_row(own, row, rows[row]->d.data(), 1);
        Block& other = touch(ok, std::int32_t(j));
        for (int row = 0; row < 6; ++row) add_row(other, row, rows[row]->d.data() + 6, 1);
        // Through sigma_m_j: h r (x) d sigma_m_j / dq over j and j's neighbours.
        const double v[3] = {h.v * b.rx.v, h.v * b.ry.v, h.v * b.rz.v};
        const double* gj = &sigma.grad[j * width];
        Block& jj = touch(ok, std::int32_t(j));
        for (int a = 0; a < 3; ++a) v_sum[a] += v[a], add_row(jj, a, gj, v[a]);
        for (int l = 0; l < slot_count; ++l) {
          if (!body.bonds.has(l, j)) continue;
          Block& m = touch(sum(ok, stencil.offset(l)), body.bonds.at(l, j));
          for (int a = 0; a < 3; ++a) add_row(m, a, gj + 6 * (l + 1), v[a]);
        }
      }
      // Through sigma_m_i: (sum_j h r) (x) d sigma_m_i / dq over i and its neighbours.
      const double* gi = &sigma.grad[i * width];
      for (int a = 0; a < 3; ++a) add_row(touch(self, std::int32_t(i)), a, gi, v_sum[a]);
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        Block& m = touch(stencil.offset(k), body.bonds.at(k, i));
        for (int a = 0; a < 3; ++a) add_row(m, a, gi + 6 * (k + 1), v_sum[a]);
      }
      // The free rows of particle i, columns in equation order.
      std::sort(used.begin(), used.end());
      for (int row = 0; row < 6; ++row) {
        if (dofs.at(i, row) < 0) continue;
        int length = 0;
        for (const auto& [particle, c] : used)
          for (int col = 0; col < 6; ++col) {
            const int eq = dofs.at(std::size_t(particle), col);
            if (eq < 0) continue;
            out.columns.push_back(eq);
            out.values.push_back(block[c][std::size_t(6 * row + col)]);
            ++length;
          }
        out.row_length.push_back(length);
      }
    }
  });

  return join_chunk_rows(chunks, dofs.count);
}

// Duals of particle i's own unknowns alone (j's are constants): the derivatives a diagonal block needs.
using D6 = Dual<6>;

template <Kinematics K, class Real>
void diagonal_blocks(const Body<Real, 3>& body, const std::function<void(std::size_t, const double*)>& sink) {
  const auto& stencil = body.stencil();
  const int slot_count = stencil.size();
  const auto slots = make_slot_constants<double>(stencil, body.material(), body.spacing());
  const auto& p = body.particles;
  const Real* u[3] = {p.ux.data(), p.uy.data(), p.uz.data()};
  const Real* t[3] = {p.tx.data(), p.ty.data(), p.tz.data()};
  struct State {
    D6 u[3], t[3];
    kernels::Quaternion<D6> q;
  };
  const auto state_of = [&](std::size_t n, bool variable) {
    State s;
    for (int a = 0; a < 3; ++a) {
      s.u[a] = variable ? D6::variable(double(u[a][n]), a) : D6(double(u[a][n]));
      s.t[a] = variable ? D6::variable(double(t[a][n]), 3 + a) : D6(double(t[a][n]));
    }
    if constexpr (K == Kinematics::finite) s.q = kernels::quaternion_of(s.t[0], s.t[1], s.t[2]);
    return s;
  };
  const auto bond = [&](const Slot& c, const State& i, const State& j) {
    const D6 dux = j.u[0] - i.u[0], duy = j.u[1] - i.u[1], duz = j.u[2] - i.u[2];
    if constexpr (K == Kinematics::finite)
      return kernels::finite_bond(c.r0x, c.r0y, c.r0z, dux, duy, duz, i.q, j.q);
    else
      return kernels::small_bond(c.r0x, c.r0y, c.r0z, c.len0_2, dux, duy, duz, 0.5 * (i.t[0] + j.t[0]),
                                 0.5 * (i.t[1] + j.t[1]), 0.5 * (i.t[2] + j.t[2]));
  };
  const auto strain = [&](const kernels::BondKinematics3<D6>& b, const Slot& c) {
    if constexpr (K == Kinematics::finite)
      return kernels::stretch_times_length(b) * kernels::inverse_sqrt(b.len2) * c.inv_len0;
    else
      return kernels::stretch_times_length(b) * c.inv_len0_2;
  };
  // sigma_m of every particle, its value alone.
  std::vector<double> sigma(body.size(), 0);
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const State si = state_of(i, false);
      for (int k = 0; k < slot_count; ++k)
        if (body.bonds.has(k, i)) {
          const Slot& c = slots[std::size_t(k)];
          sigma[i] +=
              (c.strain_weight * strain(bond(c, si, state_of(std::size_t(body.bonds.at(k, i)), false)), c)).v;
        }
    }
  });
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const State si = state_of(i, true);
      D6 sigma_i = 0.0;
      for (int k = 0; k < slot_count; ++k)
        if (body.bonds.has(k, i)) {
          const Slot& c = slots[std::size_t(k)];
          sigma_i +=
              c.strain_weight * strain(bond(c, si, state_of(std::size_t(body.bonds.at(k, i)), false)), c);
        }
      kernels::BondForce3<D6> f;
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const State sj = state_of(j, false);
        // sigma_m_j with its dependence on q_i through the bond j -> i.
        const int back = stencil.opposite(k);
        const Slot& cb = slots[std::size_t(back)];
        const D6 through_i = cb.strain_weight * strain(bond(cb, sj, si), cb);
        const D6 sigma_j = through_i + (sigma[j] - through_i.v);
        const auto b = bond(c, si, sj);
        const double kd =
            double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * c.dev_stiffness;
        kernels::add_bond_force(b, D6(kd), (sigma_i + sigma_j) * (c.hydro_weight * kernels::inverse(b.len2)),
                                f);
      }
      const D6* rows[6] = {&f.x, &f.y, &f.z, &f.tx, &f.ty, &f.tz};
      double block[36];
      for (int r = 0; r < 6; ++r)
        for (int col = 0; col < 6; ++col) block[6 * r + col] = -rows[r]->d[std::size_t(col)];  // K = -dF/dq
      sink(i, block);
    }
  });
}

}  // namespace

template <class Real>
void tangent_diagonal_blocks(const Body<Real, 3>& body, Kinematics kinematics,
                             const std::function<void(std::size_t, const double*)>& sink) {
  kinematics == Kinematics::finite ? diagonal_blocks<Kinematics::finite>(body, sink)
                                   : diagonal_blocks<Kinematics::small>(body, sink);
}

template <class Real>
SparseTransposed assemble_tangent(const Body<Real, 3>& body, Kinematics kinematics, const DofMap<3>& dofs) {
  return kinematics == Kinematics::finite ? assemble<Kinematics::finite>(body, dofs)
                                          : assemble<Kinematics::small>(body, dofs);
}

template SparseTransposed assemble_tangent(const Body<float, 3>&, Kinematics, const DofMap<3>&);
template SparseTransposed assemble_tangent(const Body<double, 3>&, Kinematics, const DofMap<3>&);
template void tangent_diagonal_blocks(const Body<float, 3>&, Kinematics,
                                      const std::function<void(std::size_t, const double*)>&);
template void tangent_diagonal_blocks(const Body<double, 3>&, Kinematics,
                                      const std::function<void(std::size_t, const double*)>&);

}  // namespace mpstopo
