#include "engine/distributed/distributed_multilevel.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/distributed/lattice_partition.h"
#include "engine/distributed/petsc_check.h"
#include "engine/distributed/rigid_mode.h"
#include "engine/model/lattice_body.h"
#include "engine/solve/lattice_aggregates.h"

namespace mpstopo::distributed {

template <class Real, int Dimension>
DistributedMultilevel<Real, Dimension>::~DistributedMultilevel() {
  release();
}

template <class Real, int Dimension>
void DistributedMultilevel<Real, Dimension>::release() {
  if (coarse_solver_) KSPDestroy(&coarse_solver_);
  if (coarse_) MatDestroy(&coarse_);
  if (rc_) VecDestroy(&rc_);
  if (yc_) VecDestroy(&yc_);
  centroid_.clear(), colour_.clear();
}

template <class Real, int Dimension>
void DistributedMultilevel<Real, Dimension>::mode_at(std::size_t p, int mode, double* out) const {
  const auto& c = centroid_[std::size_t(aggregate_[p])];
  const auto& x = position_[p];
  double arm[3] = {0, 0, 0};
  for (int axis = 0; axis < Dimension; ++axis) arm[axis] = x[std::size_t(axis)] - c[std::size_t(axis)];
  rigid_mode<Dimension>(mode, arm, rank_.body->spacing(), out);
  for (int d = 0; d < unknowns; ++d)
    if (rank_.body->particles.is_fixed(p, d)) out[d] = 0;
}

// The aggregates of the rank's own particles, and their colours. Blocks of `block` cells start at
// the rank's box (a remainder narrower than a block joins the block before it), so no aggregate
// crosses a box edge; a block's colour is its position along each axis, counted over the ranks'
// columns, modulo what keeps two blocks of a colour out of one row's reach; the face-connected
// parts of a block are coloured apart.
template <class Real, int Dimension>
void DistributedMultilevel<Real, Dimension>::aggregate(int block) {
  const auto& body = *rank_.body;
  const auto& partition = *rank_.partition;
  const std::size_t n = body.size();
  const int reach = 2 * body.stencil().reach();  // a row of A couples two bonds
  const LatticeCell lo = partition.owned_min(), hi = partition.owned_max();
  const int own_lo[3] = {lo.i, lo.j, lo.k}, own_hi[3] = {hi.i, hi.j, hi.k};
  int modulus[3] = {1, 1, 1}, first_block[3] = {0, 0, 0};
  for (int axis = 0; axis < Dimension; ++axis) {
    const auto& cuts = partition.cuts(axis);
    int narrowest = block;
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      const int width = cuts[c + 1] - cuts[c];
      narrowest = std::min(narrowest, width);
      if (cuts[c] < own_lo[axis]) first_block[axis] += std::max(1, width / block);
    }
    modulus[axis] = narrowest >= 2 * reach ? 2 : 2 * ((reach + narrowest - 1) / narrowest) + 1;
  }
  const auto block_of = [&](const LatticeCell& c, int b[3]) {
    const int cell[3] = {c.i, c.j, c.k};
    for (int axis = 0; axis < 3; ++axis) {
      if (axis >= Dimension) {
        b[axis] = 0;
        continue;
      }
      const int blocks = std::max(1, (own_hi[axis] - own_lo[axis]) / block);
      b[axis] = std::min((cell[axis] - own_lo[axis]) / block, blocks - 1);
    }
  };

  // The face-connected parts of each block, of the rank's own particles with a free unknown, at
  // their centroids (engine/solve/lattice_aggregates.h; its blocks are given as the points'
  // lattice positions, factor 1, for they start at the rank's box).
  const auto free = [&](std::size_t q) {
    for (int d = 0; d < unknowns; ++d)
      if (!body.particles.is_fixed(q, d)) return true;
    return false;
  };
  LatticeAggregates grouped = group_into_aggregates(
      n, 1,
      [&](std::size_t q) {
        int b[3];
        block_of(cell_of(body, q), b);
        const auto& x = position_[q];
        return LatticePoint{b[0], b[1], x[0], x[1], 1.0, (*rank_.owned)[q] && free(q), b[2], x[2]};
      },
      [&](std::size_t q, auto&& joined) {
        const LatticeCell c = cell_of(body, q);
        for (int axis = 0; axis < Dimension; ++axis)
          for (const int step : {-1, 1}) {
            LatticeCell next = c;
            (axis == 0 ? next.i : axis == 1 ? next.j : next.k) += step;
            if (const std::int32_t r = find_cell(body, next); r >= 0) joined(std::size_t(r));
          }
      },
      Dimension);
  aggregate_ = std::move(grouped.aggregate_of);
  const AggregateNodes& nodes = grouped.nodes;
  for (std::size_t a = 0; a < nodes.size(); ++a) centroid_.push_back({nodes.x[a], nodes.y[a], nodes.z[a]});
  int most_parts = 1, mine = std::max(1, nodes.parts());
  MPI_Allreduce(&mine, &most_parts, 1, MPI_INT, MPI_MAX, rank_.comm);
  colour_.resize(centroid_.size());
  for (std::size_t a = 0; a < centroid_.size(); ++a) {
    const int b[3] = {nodes.i[a], nodes.j[a], nodes.k[a]};
    int c = 0;
    for (int axis = Dimension - 1; axis >= 0; --axis)
      c = c * modulus[axis] + (first_block[axis] + b[axis]) % modulus[axis];
    colour_[a] = c * most_parts + nodes.part[a];
  }
  colours_ = modulus[0] * modulus[1] * modulus[2] * most_parts;
  PetscInt count = PetscInt(centroid_.size()), before = 0;
  MPI_Exscan(&count, &before, 1, MPIU_INT, MPI_SUM, rank_.comm);
  int rank = 0;
  MPI_Comm_rank(rank_.comm, &rank);
  first_aggregate_ = rank == 0 ? 0 : before;
}

// A_c by probing: for each colour and mode, the distributed product of the modes of every
// aggregate of that colour; at each own particle its row reaches at most one aggregate of the
// colour, whose entry with the particle's aggregate it adds to.
template <class Real, int Dimension>
void DistributedMultilevel<Real, Dimension>::probe(Vec layout, const Multiply& multiply,
                                                   const ToLocal& to_local) {
  const auto& body = *rank_.body;
  const std::size_t n = body.size();
  const int reach = 2 * body.stencil().reach();
  // The halo's aggregates: their global numbers and colours, from their ranks.
  Vec labels, v, w;
  MPSTOPO_PETSC(VecDuplicate(layout, &labels));
  MPSTOPO_PETSC(VecDuplicate(layout, &v));
  MPSTOPO_PETSC(VecDuplicate(layout, &w));
  std::vector<double> local;
  MPSTOPO_PETSC(VecSet(labels, -1));
  {
    PetscScalar* l;
    MPSTOPO_PETSC(VecGetArray(labels, &l));
    for (std::size_t p = 0; p < n; ++p)
      if (offset_[p] >= 0 && aggregate_[p] >= 0) {
        l[offset_[p] * unknowns] = double(first_aggregate_ + aggregate_[p]);
        l[offset_[p] * unknowns + 1] = double(colour_[std::size_t(aggregate_[p])]);
      }
    MPSTOPO_PETSC(VecRestoreArray(labels, &l));
  }
  to_local(labels, local);
  std::vector<PetscInt> label(n), colour(n);
  for (std::size_t p = 0; p < n; ++p)
    label[p] = PetscInt(std::lround(local[p * unknowns])),
    colour[p] = PetscInt(std::lround(local[p * unknowns + 1]));

  using Block = std::array<double, modes * modes>;
  std::vector<std::map<PetscInt, Block>> rows(centroid_.size());
  std::vector<PetscInt> target(n, -1);
  double zk[modes][unknowns], value[unknowns];
  for (int c = 0; c < colours_; ++c) {
    // The aggregate of colour c each own particle's row reaches, if any.
    for (std::size_t p = 0; p < n; ++p) {
      target[p] = -1;
      if (aggregate_[p] < 0) continue;
      const LatticeCell cell = cell_of(body, p);
      for (int dk = Dimension == 3 ? -reach : 0; dk <= (Dimension == 3 ? reach : 0) && target[p] < 0; ++dk)
        for (int dj = -reach; dj <= reach && target[p] < 0; ++dj)
          for (int di = -reach; di <= reach; ++di) {
            const std::int32_t q = find_cell(body, {cell.i + di, cell.j + dj, cell.k + dk});
            if (q >= 0 && colour[std::size_t(q)] == c) {
              target[p] = label[std::size_t(q)];
              break;
            }
          }
    }
    for (int l = 0; l < modes; ++l) {
      PetscScalar* vv;
      MPSTOPO_PETSC(VecSet(v, 0));
      MPSTOPO_PETSC(VecGetArray(v, &vv));
      for (std::size_t p = 0; p < n; ++p)
        if (aggregate_[p] >= 0 && colour_[std::size_t(aggregate_[p])] == c) {
          mode_at(p, l, value);
          std::copy(value, value + unknowns, vv + offset_[p] * unknowns);
        }
      MPSTOPO_PETSC(VecRestoreArray(v, &vv));
      multiply(v, w);
      const PetscScalar* ww;
      MPSTOPO_PETSC(VecGetArrayRead(w, &ww));
      for (std::size_t p = 0; p < n; ++p) {
        if (target[p] < 0) continue;
        for (int k = 0; k < modes; ++k) mode_at(p, k, zk[k]);
        Block& entry = rows[std::size_t(aggregate_[p])][target[p]];
        const PetscScalar* wp = ww + offset_[p] * unknowns;
        for (int k = 0; k < modes; ++k) {
          double s = 0;
          for (int d = 0; d < unknowns; ++d) s += zk[k][d] * wp[d];
          entry[std::size_t(k * modes + l)] += s;
        }
      }
      MPSTOPO_PETSC(VecRestoreArrayRead(w, &ww));
    }
  }
  VecDestroy(&labels), VecDestroy(&v), VecDestroy(&w);

  // A_c, blocks of modes x modes; a coarse unknown no free unknown carries (every particle of the
  // aggregate held in that direction) gets an identity equation.
  const PetscInt own = PetscInt(centroid_.size());
  const PetscInt local_size = own * modes;
  std::vector<PetscInt> diagonal(static_cast<std::size_t>(own), 0), off(static_cast<std::size_t>(own), 0);
  double trace[2] = {0, 0}, total[2];
  for (PetscInt a = 0; a < own; ++a) {
    for (const auto& [b, entry] : rows[std::size_t(a)]) {
      (b >= first_aggregate_ && b < first_aggregate_ + own ? diagonal : off)[std::size_t(a)] += 1;
      if (b == first_aggregate_ + a)
        for (int k = 0; k < modes; ++k) trace[0] += entry[std::size_t(k * modes + k)], trace[1] += 1;
    }
    diagonal[std::size_t(a)] = std::max<PetscInt>(diagonal[std::size_t(a)], 1);
  }
  MPI_Allreduce(trace, total, 2, MPI_DOUBLE, MPI_SUM, rank_.comm);
  const double mean = total[1] > 0 ? total[0] / total[1] : 1.0;
  MPSTOPO_PETSC(MatCreate(rank_.comm, &coarse_));
  MPSTOPO_PETSC(MatSetSizes(coarse_, local_size, local_size, PETSC_DETERMINE, PETSC_DETERMINE));
  MPSTOPO_PETSC(MatSetBlockSize(coarse_, modes));
  MPSTOPO_PETSC(MatSetType(coarse_, MATAIJ));
  MPSTOPO_PETSC(MatXAIJSetPreallocation(coarse_, modes, diagonal.data(), off.data(), nullptr, nullptr));
  for (PetscInt a = 0; a < own; ++a) {
    const PetscInt row = first_aggregate_ + a;
    Block& self = rows[std::size_t(a)][row];
    for (int k = 0; k < modes; ++k)
      if (!(self[std::size_t(k * modes + k)] > 1e-12 * mean)) {
        for (int j = 0; j < modes; ++j)
          self[std::size_t(k * modes + j)] = self[std::size_t(j * modes + k)] = 0;
        self[std::size_t(k * modes + k)] = mean;
      }
    for (const auto& [b, entry] : rows[std::size_t(a)])
      MPSTOPO_PETSC(MatSetValuesBlocked(coarse_, 1, &row, 1, &b, entry.data(), INSERT_VALUES));
  }
  MPSTOPO_PETSC(MatAssemblyBegin(coarse_, MAT_FINAL_ASSEMBLY));
  MPSTOPO_PETSC(MatAssemblyEnd(coarse_, MAT_FINAL_ASSEMBLY));
  if (!symmetric_) return;
  // Symmetric to rounding; exactly so, for conjugate gradients.
  Mat transpose;
  MPSTOPO_PETSC(MatTranspose(coarse_, MAT_INITIAL_MATRIX, &transpose));
  MPSTOPO_PETSC(MatAXPY(coarse_, 1.0, transpose, SAME_NONZERO_PATTERN));
  MPSTOPO_PETSC(MatScale(coarse_, 0.5));
  MatDestroy(&transpose);
}

template <class Real, int Dimension>
void DistributedMultilevel<Real, Dimension>::build(const Rank& rank, int block, std::vector<float> jacobi,
                                                   bool symmetric, Vec layout, const Multiply& multiply,
                                                   const ToLocal& to_local) {
  release();
  symmetric_ = symmetric;
  rank_ = rank;
  const auto& body = *rank.body;
  const std::size_t n = body.size();
  offset_.assign(n, -1);
  for (std::size_t p = 0; p < n; ++p)
    if ((*rank.owned)[p]) offset_[p] = rank.partition->owned_offset(cell_of(body, p));
  jacobi_ = std::move(jacobi);
  // The positions now: the products of probe() move the body's state.
  position_.assign(n, {0, 0, 0});
  const auto& particles = body.particles;
  for (std::size_t p = 0; p < n; ++p) {
    const auto x = body.reference(p);
    for (int axis = 0; axis < Dimension; ++axis) position_[p][std::size_t(axis)] = x[std::size_t(axis)];
    if (rank.deformed) {
      position_[p][0] += double(particles.ux[p]), position_[p][1] += double(particles.uy[p]);
      if constexpr (Dimension == 3) position_[p][2] += double(particles.uz[p]);
    }
  }
  aggregate(block);
  probe(layout, multiply, to_local);

  // The coarse problem's rigid modes, for the algebraic multigrid: a rigid motion of the body is,
  // on aggregate a, the translation of its centroid and the rotation itself.
  constexpr int count = modes;
  Vec nullspace[count];
  for (Vec& v : nullspace) MPSTOPO_PETSC(MatCreateVecs(coarse_, &v, nullptr));
  for (int m = 0; m < count; ++m) {
    PetscScalar* x;
    MPSTOPO_PETSC(VecGetArray(nullspace[m], &x));
    for (std::size_t a = 0; a < centroid_.size(); ++a) {
      double value[unknowns];
      rigid_mode<Dimension>(m, centroid_[a].data(), body.spacing(), value);
      for (int k = 0; k < modes; ++k)
        x[a * modes + std::size_t(k)] = k < Dimension ? value[k] : (k == m ? 1.0 : 0.0);
    }
    MPSTOPO_PETSC(VecRestoreArray(nullspace[m], &x));
  }
  set_near_null_space(coarse_, nullspace, count);

  MPSTOPO_PETSC(KSPCreate(rank.comm, &coarse_solver_));
  MPSTOPO_PETSC(KSPSetOperators(coarse_solver_, coarse_, coarse_));
  MPSTOPO_PETSC(KSPSetType(coarse_solver_, KSPPREONLY));
  PC pc;
  MPSTOPO_PETSC(KSPGetPC(coarse_solver_, &pc));
  MPSTOPO_PETSC(PCSetType(pc, PCGAMG));
  MPSTOPO_PETSC(KSPSetOptionsPrefix(coarse_solver_, "mpstopo_coarse_"));
  MPSTOPO_PETSC(KSPSetFromOptions(coarse_solver_));
  MPSTOPO_PETSC(KSPSetUp(coarse_solver_));
  MPSTOPO_PETSC(MatCreateVecs(coarse_, &rc_, &yc_));
}

template <class Real, int Dimension>
void DistributedMultilevel<Real, Dimension>::apply(Vec r, Vec z) const {
  const auto& body = *rank_.body;
  const std::size_t n = body.size();
  const double* s = rank_.scale;
  const PetscScalar* rv;
  PetscScalar *zv, *rc;
  MPSTOPO_PETSC(VecGetArrayRead(r, &rv));
  MPSTOPO_PETSC(VecGetArray(z, &zv));
  // The identity equations, then D^-1 r on the particles, in the scaled unknowns: S D^-1 S r.
  PetscInt size;
  MPSTOPO_PETSC(VecGetLocalSize(z, &size));
  for (PetscInt i = 0; i < size; ++i) zv[i] = rv[i] / rank_.identity;
  MPSTOPO_PETSC(VecGetArray(rc_, &rc));
  std::fill(rc, rc + centroid_.size() * modes, 0.0);
  double zk[unknowns];
  for (std::size_t p = 0; p < n; ++p) {
    if (offset_[p] < 0) continue;
    const PetscScalar* rp = rv + offset_[p] * unknowns;
    PetscScalar* zp = zv + offset_[p] * unknowns;
    const float* inv = &jacobi_[std::size_t(unknowns * unknowns) * p];
    double in[unknowns];
    for (int d = 0; d < unknowns; ++d) in[d] = body.particles.is_fixed(p, d) ? 0.0 : rp[d] * s[d];
    for (int d = 0; d < unknowns; ++d) {
      if (body.particles.is_fixed(p, d)) continue;
      double sum = 0;
      for (int k = 0; k < unknowns; ++k) sum += inv[unknowns * d + k] * in[k];
      zp[d] = sum * s[d];
    }
    if (aggregate_[p] < 0) continue;
    for (int k = 0; k < modes; ++k) {
      mode_at(p, k, zk);
      double dot = 0;
      for (int d = 0; d < unknowns; ++d) dot += zk[d] * rp[d];
      rc[std::size_t(aggregate_[p]) * modes + std::size_t(k)] += dot;
    }
  }
  MPSTOPO_PETSC(VecRestoreArray(rc_, &rc));
  MPSTOPO_PETSC(KSPSolve(coarse_solver_, rc_, yc_));
  const PetscScalar* yc;
  MPSTOPO_PETSC(VecGetArrayRead(yc_, &yc));
  for (std::size_t p = 0; p < n; ++p) {
    if (offset_[p] < 0 || aggregate_[p] < 0) continue;
    PetscScalar* zp = zv + offset_[p] * unknowns;
    for (int k = 0; k < modes; ++k) {
      mode_at(p, k, zk);
      const double y = yc[std::size_t(aggregate_[p]) * modes + std::size_t(k)];
      for (int d = 0; d < unknowns; ++d) zp[d] += zk[d] * y;
    }
  }
  MPSTOPO_PETSC(VecRestoreArrayRead(yc_, &yc));
  MPSTOPO_PETSC(VecRestoreArray(z, &zv));
  MPSTOPO_PETSC(VecRestoreArrayRead(r, &rv));
}

template class DistributedMultilevel<float, 2>;
template class DistributedMultilevel<double, 2>;
template class DistributedMultilevel<float, 3>;
template class DistributedMultilevel<double, 3>;

}  // namespace mpstopo::distributed
