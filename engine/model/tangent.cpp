#include "engine/model/tangent.h"

#include <algorithm>
#include <array>

#include "engine/model/chunk_rows.h"
#include "engine/model/dual.h"
#include "engine/model/force_evaluator.h"
#include "kernels/bond_model.h"

namespace mpstopo {

namespace {

using D = Dual<6>;  // derivatives with respect to (ux_i, uy_i, theta_i, ux_j, uy_j, theta_j)
using Slot = kernels::SlotConstants<double>;

struct LocalState {
  D ux, uy, theta, half_sin, half_vers;
};

template <class Real>
LocalState local_state(const kernels::StateView<Real>& p, std::size_t q, int first) {
  LocalState s;
  s.ux = D::variable(double(p.ux[q]), first);
  s.uy = D::variable(double(p.uy[q]), first + 1);
  s.theta = D::variable(double(p.theta[q]), first + 2);
  s.half_sin = sin(0.5 * s.theta);
  const D quarter = sin(0.25 * s.theta);
  s.half_vers = 2.0 * quarter * quarter;
  return s;
}

template <Kinematics K>
kernels::BondKinematics<D> dual_bond(const Slot& c, const LocalState& i, const LocalState& j) {
  const D dux = j.ux - i.ux, duy = j.uy - i.uy;
  if constexpr (K == Kinematics::finite)
    return kernels::finite_bond(c.r0x, c.r0y, dux, duy, i.half_sin, i.half_vers, j.half_sin, j.half_vers);
  else
    return kernels::small_bond(c.r0x, c.r0y, c.len0_2, dux, duy, 0.5 * (i.theta + j.theta));
}

template <Kinematics K>
D dual_strain(const kernels::BondKinematics<D>& b, const Slot& c) {
  if constexpr (K == Kinematics::finite)
    return kernels::stretch_times_length(b) * kernels::inverse_sqrt(b.len2) * c.inv_len0;
  else
    return kernels::stretch_times_length(b) * c.inv_len0_2;
}

// d sigma_m_i / d q of one particle: the part from its own dofs and from each slot's neighbour.
struct SigmaGradient {
  std::vector<double> value;  // sigma_m_i
  std::vector<double> grad;   // [(slots + 1) * 3 * p + 3 * s + dof], s = 0 self, k + 1 slot k
};

template <Kinematics K, class Real>
SigmaGradient sigma_gradients(const Body<Real, 2>& body, const kernels::StateView<Real>& p,
                              const std::vector<Slot>& slots) {
  const int slot_count = body.stencil().size();
  const std::size_t width = 3 * std::size_t(slot_count + 1);
  SigmaGradient out;
  out.value.assign(body.size(), 0);
  out.grad.assign(body.size() * width, 0);
  for_each_chunk(body.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const LocalState si = local_state(p, i, 0);
      double* g = &out.grad[i * width];
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const LocalState sj = local_state(p, j, 3);
        const D term = slots[std::size_t(k)].strain_weight *
                       dual_strain<K>(dual_bond<K>(slots[std::size_t(k)], si, sj), slots[std::size_t(k)]);
        out.value[i] += term.v;
        for (int dof = 0; dof < 3; ++dof) {
          g[dof] += term.d[std::size_t(dof)];
          g[3 * (k + 1) + dof] += term.d[std::size_t(3 + dof)];
        }
      }
    }
  });
  return out;
}

template <Kinematics K, class Real>
SparseTransposed assemble(const Body<Real, 2>& body, const kernels::StateView<Real>& p,
                          const DofMap<2>& dofs) {
  const auto& stencil = body.stencil();
  const int slot_count = stencil.size();
  const auto slots = make_slot_constants<double>(stencil, body.material(), body.spacing());
  const SigmaGradient sigma = sigma_gradients<K>(body, p, slots);
  const std::size_t width = 3 * std::size_t(slot_count + 1);

  // Local grid of 3x3 blocks by lattice offset from the row particle: two bonds reach 2R.
  const int reach = 2 * stencil.reach();
  const int side = 2 * reach + 1;
  const auto cell = [&](int di, int dj) { return std::size_t((dj + reach) * side + (di + reach)); };

  const std::size_t n = body.size();
  const std::size_t chunk_count = (n + parallel_chunk - 1) / parallel_chunk;
  std::vector<ChunkRows> chunks(chunk_count);
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    ChunkRows& out = chunks[begin / parallel_chunk];
    std::vector<std::array<double, 9>> block(std::size_t(side * side));
    std::vector<char> touched(block.size());
    std::vector<std::pair<std::int32_t, std::size_t>> used;  // (particle, cell)
    for (std::size_t i = begin; i < end; ++i) {
      std::fill(touched.begin(), touched.end(), 0);
      used.clear();
      const auto touch = [&](int di, int dj, std::int32_t particle) -> std::array<double, 9>& {
        const std::size_t c = cell(di, dj);
        if (!touched[c]) {
          touched[c] = 1;
          block[c].fill(0);
          used.push_back({particle, c});
        }
        return block[c];
      };
      // K = -dF/dq: every derivative enters with a minus sign.
      const auto add_row = [](std::array<double, 9>& b, int row, const double* d, double scale) {
        for (int col = 0; col < 3; ++col) b[std::size_t(3 * row + col)] -= scale * d[col];
      };
      touch(0, 0, std::int32_t(i));
      const LocalState si = local_state(p, i, 0);
      const double p_i = sigma.value[i];
      double v_sum[2] = {0, 0};
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const LatticeOffset ok = stencil.offset(k);
        const LocalState sj = local_state(p, j, 3);
        const auto b = dual_bond<K>(c, si, sj);
        const double kd =
            double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * c.dev_stiffness;
        const D h =
            c.hydro_weight * kernels::inverse(b.len2);  // hydrostatic force per unit (p_i + p_j), per r
        kernels::BondForce<D> f;
        kernels::add_bond_force(b, D(kd), (p_i + sigma.value[j]) * h, f);
        auto& self = touch(0, 0, std::int32_t(i));
        add_row(self, 0, f.x.d.data(), 1);
        add_row(self, 1, f.y.d.data(), 1);
        add_row(self, 2, f.torque.d.data(), 1);
        auto& other = touch(ok.di, ok.dj, std::int32_t(j));
        add_row(other, 0, f.x.d.data() + 3, 1);
        add_row(other, 1, f.y.d.data() + 3, 1);
        add_row(other, 2, f.torque.d.data() + 3, 1);
        // Through sigma_m_j: h r (x) d sigma_m_j / dq over j and j's neighbours.
        const double vx = h.v * b.rx.v, vy = h.v * b.ry.v;
        v_sum[0] += vx;
        v_sum[1] += vy;
        const double* gj = &sigma.grad[j * width];
        auto& jj = touch(ok.di, ok.dj, std::int32_t(j));
        add_row(jj, 0, gj, vx);
        add_row(jj, 1, gj, vy);
        for (int l = 0; l < slot_count; ++l) {
          if (!body.bonds.has(l, j)) continue;
          const LatticeOffset ol = stencil.offset(l);
          auto& m = touch(ok.di + ol.di, ok.dj + ol.dj, body.bonds.at(l, j));
          add_row(m, 0, gj + 3 * (l + 1), vx);
          add_row(m, 1, gj + 3 * (l + 1), vy);
        }
      }
      // Through sigma_m_i: (sum_j h r) (x) d sigma_m_i / dq over i and its neighbours.
      const double* gi = &sigma.grad[i * width];
      add_row(touch(0, 0, std::int32_t(i)), 0, gi, v_sum[0]);
      add_row(touch(0, 0, std::int32_t(i)), 1, gi, v_sum[1]);
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const LatticeOffset ok = stencil.offset(k);
        auto& m = touch(ok.di, ok.dj, body.bonds.at(k, i));
        add_row(m, 0, gi + 3 * (k + 1), v_sum[0]);
        add_row(m, 1, gi + 3 * (k + 1), v_sum[1]);
      }
      // Emit the free rows of particle i, columns in equation order.
      std::sort(used.begin(), used.end());
      for (int row = 0; row < 3; ++row) {
        if (dofs.at(i, row) < 0) continue;
        int length = 0;
        for (const auto& [particle, c] : used)
          for (int col = 0; col < 3; ++col) {
            const int eq = dofs.at(std::size_t(particle), col);
            if (eq < 0) continue;
            out.columns.push_back(eq);
            out.values.push_back(block[c][std::size_t(3 * row + col)]);
            ++length;
          }
        out.row_length.push_back(length);
      }
    }
  });

  return join_chunk_rows(chunks, dofs.count);
}

// sigma_m_i of (7) as a dual number of (q_i, q_j) for one neighbour j, and its value alone.
template <Kinematics K, class Real>
D sigma_term(const kernels::StateView<Real>& state, const std::vector<Slot>& slots, const LocalState& si,
             int k, std::size_t j) {
  const LocalState sj = local_state(state, j, 3);
  const Slot& c = slots[std::size_t(k)];
  return c.strain_weight * dual_strain<K>(dual_bond<K>(c, si, sj), c);
}

template <Kinematics K, class Real>
void diagonal_blocks(const Body<Real, 2>& body, const kernels::StateView<Real>& p,
                     const std::function<void(std::size_t, const double*)>& sink) {
  const auto& stencil = body.stencil();
  const int slot_count = stencil.size();
  const auto slots = make_slot_constants<double>(stencil, body.material(), body.spacing());
  const std::size_t n = body.size();
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      double b[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      const LocalState si = local_state(p, i, 0);
      // sigma_m_i and its derivative with respect to q_i.
      double sigma_i = 0, dsigma_i[3] = {0, 0, 0};
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const D t = sigma_term<K>(p, slots, si, k, std::size_t(body.bonds.at(k, i)));
        sigma_i += t.v;
        for (int d = 0; d < 3; ++d) dsigma_i[d] += t.d[std::size_t(d)];
      }
      const double p_i = sigma_i;
      double v_sum[2] = {0, 0};
      for (int k = 0; k < slot_count; ++k) {
        if (!body.bonds.has(k, i)) continue;
        const Slot& c = slots[std::size_t(k)];
        const std::size_t j = std::size_t(body.bonds.at(k, i));
        const LocalState sj = local_state(p, j, 3);
        // sigma_m_j, and its derivative with respect to q_i through the bond j -> i.
        const LocalState sj_own = local_state(p, j, 0);
        double sigma_j = 0, dsigma_j_dqi[3] = {0, 0, 0};
        for (int l = 0; l < slot_count; ++l) {
          if (!body.bonds.has(l, j)) continue;
          const std::size_t m = std::size_t(body.bonds.at(l, j));
          const D t = sigma_term<K>(p, slots, sj_own, l, m);
          sigma_j += t.v;
          if (m == i)
            for (int d = 0; d < 3; ++d) dsigma_j_dqi[d] = t.d[std::size_t(3 + d)];
        }
        const auto bond = dual_bond<K>(c, si, sj);
        const double kd =
            double(body.bonds.pair_factor[std::size_t(k) * body.bonds.stride + i]) * c.dev_stiffness;
        const D h = c.hydro_weight * kernels::inverse(bond.len2);
        kernels::BondForce<D> f;
        kernels::add_bond_force(bond, D(kd), (p_i + sigma_j) * h, f);
        const double vx = h.v * bond.rx.v, vy = h.v * bond.ry.v;
        v_sum[0] += vx;
        v_sum[1] += vy;
        for (int col = 0; col < 3; ++col) {  // K = -dF/dq
          b[col] -= f.x.d[std::size_t(col)] + vx * dsigma_j_dqi[col];
          b[3 + col] -= f.y.d[std::size_t(col)] + vy * dsigma_j_dqi[col];
          b[6 + col] -= f.torque.d[std::size_t(col)];
        }
      }
      for (int col = 0; col < 3; ++col) {
        b[col] -= v_sum[0] * dsigma_i[col];
        b[3 + col] -= v_sum[1] * dsigma_i[col];
      }
      sink(i, b);
    }
  });
}

}  // namespace

template <class Real>
void tangent_diagonal_blocks(const Body<Real, 2>& body, Kinematics kinematics,
                             const std::function<void(std::size_t, const double*)>& sink,
                             const kernels::StateView<Real>* state) {
  const kernels::StateView<Real> at = state ? *state : body.state_view();
  kinematics == Kinematics::finite ? diagonal_blocks<Kinematics::finite>(body, at, sink)
                                   : diagonal_blocks<Kinematics::small>(body, at, sink);
}

template <class Real>
SparseTransposed assemble_tangent(const Body<Real, 2>& body, Kinematics kinematics, const DofMap<2>& dofs,
                                  const kernels::StateView<Real>* state) {
  const kernels::StateView<Real> at = state ? *state : body.state_view();
  return kinematics == Kinematics::finite ? assemble<Kinematics::finite>(body, at, dofs)
                                          : assemble<Kinematics::small>(body, at, dofs);
}

template SparseTransposed assemble_tangent(const Body<float, 2>&, Kinematics, const DofMap<2>&,
                                           const kernels::StateView<float>*);
template SparseTransposed assemble_tangent(const Body<double, 2>&, Kinematics, const DofMap<2>&,
                                           const kernels::StateView<double>*);
template void tangent_diagonal_blocks(const Body<float, 2>&, Kinematics,
                                      const std::function<void(std::size_t, const double*)>&,
                                      const kernels::StateView<float>*);
template void tangent_diagonal_blocks(const Body<double, 2>&, Kinematics,
                                      const std::function<void(std::size_t, const double*)>&,
                                      const kernels::StateView<double>*);

}  // namespace mpstopo
