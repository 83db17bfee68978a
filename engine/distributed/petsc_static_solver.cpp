#include "engine/distributed/petsc_static_solver.h"

#include <petscsnes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "engine/distributed/distributed_multilevel.h"
#include "engine/distributed/lattice_partition.h"
#include "engine/distributed/petsc_check.h"
#include "engine/distributed/rigid_mode.h"
#include "engine/model/dof_map.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/lattice_body.h"
#include "engine/model/residual.h"
#include "engine/model/state_columns.h"
#include "engine/model/support_check.h"
#include "engine/model/tangent.h"
#include "engine/solve/multilevel_preconditioner.h"
#include "engine/solve/solve_budget.h"
#include "engine/solve/solver_policy.h"

namespace mpstopo::distributed {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The columns of a static scene's particles that are not found by its solve: cells, flags, loads
// and birth stages, 41 bytes a particle in 3D against the 233 of all the columns (in double).
// Rank 0 keeps these of the whole body while it solves its box, and gives the whole body back
// after, at rest (state, forces and stresses zero, the identity rotation) until the equilibrium
// is filled in.
template <class Real, int Dimension>
class ReferenceColumns {
 public:
  void take(const Particles<Real, Dimension>& p) {
    i_ = p.i, j_ = p.j, flags_ = p.flags, birth_stage_ = p.birth_stage;
    if constexpr (Dimension == 3) k_ = p.k;
    const auto load = load_columns(p);
    for (std::size_t d = 0; d < load.size(); ++d) load_[d] = *load[d];
  }
  void give_back(Particles<Real, Dimension>& p) {
    p.resize(i_.size());
    p.i.swap(i_), p.j.swap(j_), p.flags.swap(flags_), p.birth_stage.swap(birth_stage_);
    if constexpr (Dimension == 3) p.k.swap(k_);
    const auto load = load_columns(p);
    for (std::size_t d = 0; d < load.size(); ++d) load[d]->swap(load_[d]);
    *this = {};
  }

 private:
  Column<std::int32_t> i_, j_, k_, birth_stage_;
  Column<std::uint8_t> flags_;
  std::array<Column<Real>, Dimension> load_;
};

// One rank's part of the solve: its box's particles and a halo, their bonds, and the PETSc
// objects of the whole system.
//
// The halo is three bond reaches deep, so that everything a row of an owned particle reads is
// what the whole body has: its force reads the neighbours' state and hydrostatic stress (one
// reach), their stress the state of theirs (two), and the pair factors of the surface correction
// of those bonds the neighbourhoods of their ends (three). With it the engine's kernels and
// tangent run unchanged on the rank's particles after one exchange of the state a residual; the
// cost is the halo's particles evaluated on two ranks.
template <class Real, int Dimension>
class RankStatics {
 public:
  static constexpr int unknowns = ParticleFlags<Dimension>::dofs;

  // keeps_whole: this rank gathers the equilibrium into the whole body (rank 0, which writes the
  // files). Every rank takes its particles out of the whole body (its columns are emptied, not
  // copied); the rank that keeps it keeps its reference columns, and gives it back after the solve.
  // `whole` is the whole body, or on a rank that does not keep it, its part (its box and halo at
  // least); partition: the ranks' boxes.
  RankStatics(Body<Real, Dimension>& whole, const StaticSettings& settings, MPI_Comm comm,
              const LatticePartition& partition, bool keeps_whole)
      : settings_(settings),
        comm_(comm),
        keeps_whole_(keeps_whole),
        budget_(settings.max_seconds, settings.interrupt),
        partition_(&partition),
        local_(whole.material(), whole.spacing(), whole.stencil().influence_radius(), whole.correction()) {
    for (int d = 0; d < unknowns; ++d) scale_[d] = d < Dimension ? 1.0 : whole.spacing();
    take_particles(whole, rank_halo(whole.stencil().reach()));
    f_ext_ = owned_load_norm();
    create_vectors();
  }

  ~RankStatics() {
    release_solver();
    if (scatter_) VecScatterDestroy(&scatter_);
    for (Vec* v : {&x_, &f_, &x_local_})
      if (*v) VecDestroy(v);
  }

  // The solver's objects (SNES, its matrices, the preconditioner), once the solve is done: what
  // deliver() then copies does not add to the solve's peak of memory.
  void release_solver() {
    if (snes_) SNESDestroy(&snes_);
    if (convergence_) KSPConvergedDefaultDestroy(convergence_), convergence_ = nullptr;
    if (matrix_) MatDestroy(&matrix_);
    if (jacobian_) MatDestroy(&jacobian_);
    for (Vec* v : {&base_, &trial_, &minus_})
      if (*v) VecDestroy(v);
    multilevel_.reset();
  }
  RankStatics(const RankStatics&) = delete;
  RankStatics& operator=(const RankStatics&) = delete;

  StaticResult solve() {
    StaticResult result;
    create_solver();
    const auto one_load = [&](double load) {
      if (stopped_) return false;
      lambda_ = load;
      const bool finite = settings_.kinematics == Kinematics::finite;
      MPSTOPO_PETSC(SNESSetTolerances(snes_, settings_.tolerance * load * f_ext_, 0, finite ? 1e-12 : 0,
                                      finite ? 25 : 1, 1000000));
      MPSTOPO_PETSC(SNESSolve(snes_, nullptr, x_));
      SNESConvergedReason reason;
      MPSTOPO_PETSC(SNESGetConvergedReason(snes_, &reason));
      PetscInt its = 0, linear = 0;
      MPSTOPO_PETSC(SNESGetIterationNumber(snes_, &its));
      MPSTOPO_PETSC(SNESGetLinearSolveIterations(snes_, &linear));
      result.iterations += finite ? its : 1;
      result.krylov_iterations += linear;
      evaluate_residual(x_, f_);
      const double r = std::sqrt(free_norm2_);
      if (!finite) {
        KSP ksp;
        KSPConvergedReason linear_reason;
        MPSTOPO_PETSC(SNESGetKSP(snes_, &ksp));
        MPSTOPO_PETSC(KSPGetConvergedReason(ksp, &linear_reason));
        if (linear_reason < 0) {
          result.failure =
              std::string("the Krylov solve did not converge (") + KSPConvergedReasons[linear_reason] + ")";
          return false;
        }
      } else if (reason < 0) {
        result.failure =
            std::string("Newton's method did not converge (") + SNESConvergedReasons[reason] + ")";
        return false;
      }
      if (r <= settings_.tolerance * load * f_ext_) return true;
      // In single precision the kernels' residual has a floor of float's resolution.
      if (std::is_same_v<Real, float>) {
        result.at_working_precision = true;
        return true;
      }
      result.failure = "the residual of the forces, " + std::to_string(r / f_ext_) +
                       " of the load, is above the tolerance";
      return false;
    };
    if (one_load(1.0)) {
      result.converged = true;
      result.load_steps = 1;
    } else if (settings_.kinematics == Kinematics::finite) {
      // Load increments from the reference, growing by half after a success and halving after a
      // failure, as the engine's Newton method takes them.
      Vec accepted;
      MPSTOPO_PETSC(VecDuplicate(x_, &accepted));
      MPSTOPO_PETSC(VecSet(x_, 0));
      MPSTOPO_PETSC(VecCopy(x_, accepted));
      double done = 0, step = 0.25;
      result.load_steps = 0;
      while (done < 1 && step >= 1e-4 && result.iterations < settings_.max_iterations && !stopped_) {
        const double next = std::min(1.0, done + step);
        if (one_load(next)) {
          done = next, step *= 1.5, ++result.load_steps;
          MPSTOPO_PETSC(VecCopy(x_, accepted));
        } else {
          MPSTOPO_PETSC(VecCopy(accepted, x_));
          step *= 0.5;
        }
      }
      VecDestroy(&accepted);
      result.converged = done >= 1;
      if (result.converged) result.failure.clear();
    }
    if (stopped_) {
      result.converged = false;
      result.interrupted = stop_reason_ == "interrupted";
      result.failure = stop_reason_;
    }
    evaluate_residual(x_, f_);
    result.residual = f_ext_ > 0 ? std::sqrt(free_norm2_) / f_ext_ : std::sqrt(free_norm2_);
    result.setup_seconds = assembly_seconds_;
    return result;
  }

  // The equilibrium, with its forces and stresses, into the body: on the rank that keeps the whole
  // body, every rank's owned particles, sent rank by rank (a buffer of one rank's, not of the
  // whole body); on another, the body becomes the rank's own particles, its box and halo (the
  // cells next to an owned one, which its piece of the .vtu averages at the corners), in the whole
  // body's order. `owned` receives the indices of this rank's particles in the body as it is left.
  // Call it once, after the solve: it moves the rank's particles out.
  void deliver(Body<Real, Dimension>& whole, std::vector<std::size_t>& owned) {
    evaluate_von_mises(local_, settings_.kinematics, BondVonMises::invariant, settings_.kernel);
    if (keeps_whole_) reference_.give_back(whole.particles);
    const auto state = state_columns(local_.particles), force = force_columns(local_.particles);
    const auto whole_state = state_columns(whole.particles), whole_force = force_columns(whole.particles);
    constexpr std::size_t values = 2 * unknowns + 2;  // state, forces, sigma_m, von Mises
    std::vector<std::int32_t> cells;                  // i, j, k of each particle sent
    std::vector<double> packed;
    owned.clear();
    for (std::size_t p = 0; p < local_.size(); ++p) {
      if (!owned_[p]) continue;
      const std::size_t q = std::size_t(source_[p]);
      if (keeps_whole_) {
        owned.push_back(q);
        for (int d = 0; d < unknowns; ++d) {
          (*whole_state[std::size_t(d)])[q] = (*state[std::size_t(d)])[p];
          (*whole_force[std::size_t(d)])[q] = (*force[std::size_t(d)])[p];
        }
        whole.particles.sigma_m[q] = local_.particles.sigma_m[p];
        whole.particles.von_mises[q] = local_.particles.von_mises[p];
        continue;
      }
      owned.push_back(p);
      const LatticeCell c = cell_of(local_, p);
      cells.insert(cells.end(), {c.i, c.j, c.k});
      for (int d = 0; d < unknowns; ++d) packed.push_back(double((*state[std::size_t(d)])[p]));
      for (int d = 0; d < unknowns; ++d) packed.push_back(double((*force[std::size_t(d)])[p]));
      packed.push_back(double(local_.particles.sigma_m[p]));
      packed.push_back(double(local_.particles.von_mises[p]));
    }
    if (!keeps_whole_) {
      MPI_Send(cells.data(), int(cells.size()), MPI_INT32_T, 0, 0, comm_);
      MPI_Send(packed.data(), int(packed.size()), MPI_DOUBLE, 0, 1, comm_);
      whole.particles = std::move(local_.particles);
      return;
    }
    int size = 1;
    MPI_Comm_size(comm_, &size);
    // The other ranks name their particles by cell (they hold parts, not the whole body).
    LatticeIndex index;
    Lattice<Body<Real, Dimension>>::build_index(whole.particles, index, 0);
    for (int from = 1; from < size; ++from) {
      MPI_Status status;
      int count = 0;
      MPI_Probe(from, 0, comm_, &status);
      MPI_Get_count(&status, MPI_INT32_T, &count);
      cells.resize(std::size_t(count));
      packed.resize(std::size_t(count / 3) * values);
      MPI_Recv(cells.data(), count, MPI_INT32_T, from, 0, comm_, MPI_STATUS_IGNORE);
      MPI_Recv(packed.data(), int(packed.size()), MPI_DOUBLE, from, 1, comm_, MPI_STATUS_IGNORE);
      for (std::size_t c = 0; c < cells.size() / 3; ++c) {
        const std::int32_t found =
            Lattice<Body<Real, Dimension>>::find(index, {cells[3 * c], cells[3 * c + 1], cells[3 * c + 2]});
        if (found < 0) throw std::logic_error("solve_static_petsc: a rank sent a cell the whole body lacks");
        const std::size_t q = std::size_t(found);
        const double* v = packed.data() + c * values;
        for (int d = 0; d < unknowns; ++d) {
          (*whole_state[std::size_t(d)])[q] = Real(v[d]);
          (*whole_force[std::size_t(d)])[q] = Real(v[unknowns + d]);
        }
        whole.particles.sigma_m[q] = Real(v[2 * unknowns]);
        whole.particles.von_mises[q] = Real(v[2 * unknowns + 1]);
      }
    }
    if constexpr (Dimension == 3)
      if (settings_.kinematics == Kinematics::finite) evaluate_quaternions(whole.particles, settings_.kernel);
  }

  // The body's highest natural frequency by the power iteration of highest_frequency
  // (engine/solve/frequencies.cpp) on M^-1 K over the ranks, with the linear model's products, and
  // from it the stability limit 2 / (1.02 omega). In the scaled unknowns (a rotation times l0) the
  // stiffness is S^-1 K S^-1 and the mass S^-1 M S^-1: m a translation, I / l0^2 a rotation. The
  // start is a fixed pseudo-random vector drawn from each unknown's lattice cell, so that it does
  // not depend on the ranks. Overwrites the rank's particles' state (the solve starts from the
  // warm start already taken); the held and empty rows' identities are zero rows here.
  double stability_limit(int iterations = 60) {
    const double l0 = local_.spacing(), m = local_.mass(), rotation_mass = local_.spin_inertia() / (l0 * l0);
    Vec q, y, mq, mass, inverse_mass;
    for (Vec* v : {&q, &y, &mq, &mass, &inverse_mass}) MPSTOPO_PETSC(VecDuplicate(x_, v));
    PetscScalar *qv, *mv, *iv;
    MPSTOPO_PETSC(VecGetArray(q, &qv));
    MPSTOPO_PETSC(VecGetArray(mass, &mv));
    MPSTOPO_PETSC(VecGetArray(inverse_mass, &iv));
    PetscInt free_unknowns = 0, mine = 0;
    for (PetscInt o = 0; o < partition_->owned_nodes(); ++o) {
      const PetscInt p = owned_particle_[std::size_t(o)];
      for (int d = 0; d < unknowns; ++d) {
        const PetscInt row = o * unknowns + d;
        const bool free = p >= 0 && !local_.particles.is_fixed(std::size_t(p), d);
        // A draw in [-0.5, 0.5) by splitmix64 of the unknown's lattice cell and direction, the same
        // whatever the ranks (PETSc's node numbers are not).
        const LatticeCell c = partition_->owned_cell(o);
        const std::uint64_t cell = (std::uint64_t(std::uint32_t(c.k)) << 42) ^
                                   (std::uint64_t(std::uint32_t(c.j)) << 21) ^
                                   std::uint64_t(std::uint32_t(c.i));
        std::uint64_t z = cell * unknowns + std::uint64_t(d) + 0x9E3779B97F4A7C15ull;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        qv[row] = free ? 1e-3 * l0 * (double(z >> 11) / double(1ull << 53) - 0.5) : 0.0;
        // Zero on the held and empty rows: M^-1 K keeps them zero (their equations are identities).
        mv[row] = free ? (d < Dimension ? m : rotation_mass) : 0.0;
        iv[row] = free ? 1 / mv[row] : 0.0;
        mine += free;
      }
    }
    MPSTOPO_PETSC(VecRestoreArray(inverse_mass, &iv));
    MPSTOPO_PETSC(VecRestoreArray(mass, &mv));
    MPSTOPO_PETSC(VecRestoreArray(q, &qv));
    MPI_Allreduce(&mine, &free_unknowns, 1, MPIU_INT, MPI_SUM, comm_);
    double lambda = 0;
    for (int it = 0; it < iterations; ++it) {
      multiply(q, y);  // y = K' q
      PetscScalar qkq = 0, qmq = 0;
      MPSTOPO_PETSC(VecDot(y, q, &qkq));
      MPSTOPO_PETSC(VecPointwiseMult(mq, q, mass));
      MPSTOPO_PETSC(VecDot(mq, q, &qmq));
      if (!(qmq > 0)) break;  // every unknown held
      lambda = qkq / qmq;
      // q <- M'^-1 K' q, scaled back to a small amplitude.
      MPSTOPO_PETSC(VecPointwiseMult(q, y, inverse_mass));
      PetscReal norm = 0;
      MPSTOPO_PETSC(VecNorm(q, NORM_2, &norm));
      if (!(norm > 0)) break;
      MPSTOPO_PETSC(VecScale(q, 1e-3 * l0 * std::sqrt(double(free_unknowns)) / norm));
    }
    for (Vec* v : {&q, &y, &mq, &mass, &inverse_mass}) VecDestroy(v);
    const double omega = std::sqrt(std::max(lambda, 0.0));
    return omega > 0 ? 2 / (1.02 * omega) : 0;
  }

 private:
  // |f_ext| over every rank's owned particles: the whole body's load_norm (engine/model/residual.h),
  // summed in another order.
  double owned_load_norm() const {
    const auto load = load_columns(local_.particles);
    double mine = 0, all = 0;
    for (std::size_t p = 0; p < local_.size(); ++p)
      if (owned_[p])
        for (const auto* column : load) mine += double((*column)[p]) * double((*column)[p]);
    MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, comm_);
    return std::sqrt(all);
  }

  // The particles of this rank's box and its halo, in the whole body's order, with their bonds
  // and surface correction built from those cells alone.
  void take_particles(Body<Real, Dimension>& whole, int halo) {
    const LatticeCell lo = partition_->owned_min(), hi = partition_->owned_max();
    std::vector<bool> keep(whole.size());
    for (std::size_t p = 0; p < whole.size(); ++p) {
      const LatticeCell c = cell_of(whole, p);
      keep[p] = c.i >= lo.i - halo && c.i < hi.i + halo && c.j >= lo.j - halo && c.j < hi.j + halo &&
                (Dimension == 2 || (c.k >= lo.k - halo && c.k < hi.k + halo));
      if (keep[p]) source_.push_back(std::int32_t(p));
    }
    if (keeps_whole_) reference_.take(whole.particles);
    local_.particles = std::move(whole.particles);
    whole.particles.resize(0);  // a moved-from vector's state is unspecified
    local_.particles.compact(keep);
    // compact() keeps the columns' capacity (a design's births grow into it); a rank's body
    // returns what the whole body's columns held beyond its box.
    local_.particles.resize(local_.size());
    local_.rebuild_bonds();
    owned_particle_.assign(std::size_t(partition_->owned_nodes()), -1);
    for (std::size_t p = 0; p < local_.size(); ++p) {
      const LatticeCell c = cell_of(local_, p);
      node_.push_back(partition_->node(c));
      owned_.push_back(partition_->owns(c));
      if (owned_.back()) owned_particle_[std::size_t(partition_->owned_offset(c))] = PetscInt(p);
    }
    dofs_ = DofMap<Dimension>::of(local_.particles);
    unknown_of_equation_.assign(std::size_t(dofs_.count), 0);
    for (std::size_t p = 0; p < local_.size(); ++p)
      for (int d = 0; d < unknowns; ++d)
        if (const int e = dofs_.at(p, d); e >= 0)
          unknown_of_equation_[std::size_t(e)] = p * unknowns + std::size_t(d);
  }

  void create_vectors() {
    MPSTOPO_PETSC(DMCreateGlobalVector(partition_->dm(), &x_));
    MPSTOPO_PETSC(VecDuplicate(x_, &f_));
    MPSTOPO_PETSC(VecCreateSeq(PETSC_COMM_SELF, PetscInt(local_.size() * unknowns), &x_local_));
    std::vector<PetscInt> blocks(node_.begin(), node_.end());
    IS from;
    MPSTOPO_PETSC(ISCreateBlock(PETSC_COMM_SELF, unknowns, PetscInt(blocks.size()), blocks.data(),
                                PETSC_COPY_VALUES, &from));
    MPSTOPO_PETSC(VecScatterCreate(x_, from, x_local_, nullptr, &scatter_));
    ISDestroy(&from);
    // The warm start: the whole body's state of the owned particles, scaled.
    PetscScalar* x;
    MPSTOPO_PETSC(VecGetArray(x_, &x));
    const auto columns = state_columns(local_.particles);
    for (PetscInt o = 0; o < partition_->owned_nodes(); ++o)
      for (int d = 0; d < unknowns; ++d) {
        const PetscInt p = owned_particle_[std::size_t(o)];
        x[o * unknowns + d] = p < 0 ? 0.0 : double((*columns[std::size_t(d)])[std::size_t(p)]) * scale_[d];
      }
    MPSTOPO_PETSC(VecRestoreArray(x_, &x));
  }

  // The global state into the rank's particles (halo included), unscaled.
  void scatter_state(Vec x) {
    MPSTOPO_PETSC(VecScatterBegin(scatter_, x, x_local_, INSERT_VALUES, SCATTER_FORWARD));
    MPSTOPO_PETSC(VecScatterEnd(scatter_, x, x_local_, INSERT_VALUES, SCATTER_FORWARD));
    const PetscScalar* xl;
    MPSTOPO_PETSC(VecGetArrayRead(x_local_, &xl));
    const auto columns = state_columns(local_.particles);
    for (std::size_t p = 0; p < local_.size(); ++p)
      for (int d = 0; d < unknowns; ++d)
        (*columns[std::size_t(d)])[p] = Real(xl[p * unknowns + std::size_t(d)] / scale_[d]);
    MPSTOPO_PETSC(VecRestoreArrayRead(x_local_, &xl));
    if constexpr (Dimension == 3)
      if (settings_.kinematics == Kinematics::finite)
        evaluate_quaternions(local_.particles, settings_.kernel);
  }

  // F(x) = -(lambda f_ext + f_int(x)), scaled; identity equations (times the stiffness's mean
  // diagonal) for the held unknowns and the empty cells. Leaves |F| over the free unknowns, the
  // engine's residual, in free_norm2_.
  void evaluate_residual(Vec x, Vec f, bool with_norm = true) {
    evaluate_residual(x, f, with_norm, settings_.kinematics);
  }
  void evaluate_residual(Vec x, Vec f, bool with_norm, Kinematics kinematics) {
    scatter_state(x);
    evaluate_forces(local_, kinematics, settings_.kernel);
    const auto force = force_columns(local_.particles);
    const auto load = load_columns(local_.particles);
    const PetscScalar* xv;
    PetscScalar* fv;
    MPSTOPO_PETSC(VecGetArrayRead(x, &xv));
    MPSTOPO_PETSC(VecGetArray(f, &fv));
    double norm2 = 0;
    for (PetscInt o = 0; o < partition_->owned_nodes(); ++o) {
      const PetscInt p = owned_particle_[std::size_t(o)];
      for (int d = 0; d < unknowns; ++d) {
        const PetscInt row = o * unknowns + d;
        if (p < 0 || local_.particles.is_fixed(std::size_t(p), d)) {
          fv[row] = identity_ * xv[row];
          continue;
        }
        const std::size_t q = std::size_t(p);
        const double applied = d < Dimension ? lambda_ * double((*load[std::size_t(d)])[q]) : 0.0;
        const double r = (applied + double((*force[std::size_t(d)])[q])) / scale_[d];
        fv[row] = -r;
        norm2 += r * r;
      }
    }
    MPSTOPO_PETSC(VecRestoreArray(f, &fv));
    MPSTOPO_PETSC(VecRestoreArrayRead(x, &xv));
    if (with_norm) MPI_Allreduce(&norm2, &free_norm2_, 1, MPI_DOUBLE, MPI_SUM, comm_);
  }

  // y = A x of the small model, matrix-free: F(x) without the load (the model is linear).
  void multiply(Vec x, Vec y) {
    const double load = lambda_;
    lambda_ = 0;
    evaluate_residual(x, y, false, Kinematics::small);
    lambda_ = load;
  }

  // w = J(x_k) v, the tangent's product about the Newton iterate x_k (base_) by central
  // differences of the residual, as the engine's matrix-free Newton takes them
  // (engine/solve/newton_step.cpp): h moves the largest unknown of v by 1e-6 l0 (a rotation, scaled
  // by l0, by 1e-6 rad), truncation error ~1e-12 and rounding ~1e-10 of the product. PETSc's
  // forward differences (MFFD) err by ~1e-6 of a product, which GMRES's long recurrences under
  // this preconditioner amplified into hundreds of iterations a Newton step.
  void tangent_product(Vec v, Vec w) {
    PetscReal largest = 0;
    MPSTOPO_PETSC(VecNorm(v, NORM_INFINITY, &largest));
    if (!(largest > 0)) {
      MPSTOPO_PETSC(VecSet(w, 0));
      return;
    }
    const double h = 1e-6 * local_.spacing() / largest;
    MPSTOPO_PETSC(VecWAXPY(trial_, h, v, base_));
    evaluate_residual(trial_, w, false);
    MPSTOPO_PETSC(VecWAXPY(trial_, -h, v, base_));
    evaluate_residual(trial_, minus_, false);
    MPSTOPO_PETSC(VecAXPBY(w, -1 / (2 * h), 1 / (2 * h), minus_));
  }

  // z = M^-1 r.
  void precondition(Vec r, Vec z) { multilevel_->apply(r, z); }

  // The distributed multilevel preconditioner of the operator `product` (the linear stiffness,
  // or the tangent at a Newton iterate).
  void build_multilevel(std::vector<float> jacobi, bool symmetric,
                        const typename DistributedMultilevel<Real, Dimension>::Multiply& product) {
    const auto start = Clock::now();
    const typename DistributedMultilevel<Real, Dimension>::Rank rank{
        &local_, &dofs_,    &owned_, partition_,
        scale_,  identity_, comm_,   settings_.kinematics == Kinematics::finite};
    const MultilevelShape shape = multilevel_shape<Dimension>(solver_policy_for<Dimension>(settings_),
                                                              local_.size(), local_.stencil().reach());
    multilevel_->build(rank, shape.block, std::move(jacobi), symmetric, x_, product,
                       [&](Vec v, std::vector<double>& out) { to_local(v, out); });
    assembly_seconds_ += seconds_since(start);
  }

  // A global vector's values at the rank's particles, halo included.
  void to_local(Vec v, std::vector<double>& out) {
    MPSTOPO_PETSC(VecScatterBegin(scatter_, v, x_local_, INSERT_VALUES, SCATTER_FORWARD));
    MPSTOPO_PETSC(VecScatterEnd(scatter_, v, x_local_, INSERT_VALUES, SCATTER_FORWARD));
    const PetscScalar* xl;
    MPSTOPO_PETSC(VecGetArrayRead(x_local_, &xl));
    out.assign(xl, xl + local_.size() * unknowns);
    MPSTOPO_PETSC(VecRestoreArrayRead(x_local_, &xl));
  }

  // The tangent of the owned rows at x, scaled, into the matrix (created and preallocated on the
  // first call, from the pattern of the first tangent).
  void assemble(Vec x, Mat m) {
    const auto start = Clock::now();
    scatter_state(x);
    const SparseTransposed tangent = assemble_tangent(local_, settings_.kinematics, dofs_);
    if (identity_ == 0) identity_ = mean_diagonal(tangent);
    if (!preallocated_) preallocate(m, tangent), preallocated_ = true;
    MPSTOPO_PETSC(MatZeroEntries(m));
    std::vector<PetscInt> columns;
    std::vector<PetscScalar> values;
    for (PetscInt o = 0; o < partition_->owned_nodes(); ++o) {
      const PetscInt p = owned_particle_[std::size_t(o)];
      for (int d = 0; d < unknowns; ++d) {
        const PetscInt row = (partition_->first_node() + o) * unknowns + d;
        const int e = p < 0 ? -1 : dofs_.at(std::size_t(p), d);
        if (e < 0) {
          MPSTOPO_PETSC(MatSetValue(m, row, row, identity_, INSERT_VALUES));
          continue;
        }
        columns.clear(), values.clear();
        for (SparseTransposed::InnerIterator it(tangent, e); it; ++it) {
          const std::size_t u = unknown_of_equation_[std::size_t(it.row())];
          const int b = int(u % unknowns);
          columns.push_back(node_[u / unknowns] * unknowns + b);
          values.push_back(it.value() / (scale_[d] * scale_[b]));
        }
        MPSTOPO_PETSC(
            MatSetValues(m, 1, &row, PetscInt(columns.size()), columns.data(), values.data(), INSERT_VALUES));
      }
    }
    MPSTOPO_PETSC(MatAssemblyBegin(m, MAT_FINAL_ASSEMBLY));
    MPSTOPO_PETSC(MatAssemblyEnd(m, MAT_FINAL_ASSEMBLY));
    assembly_seconds_ += seconds_since(start);
  }

  // The mean of the scaled diagonal over every rank's free unknowns: the identity equations'
  // coefficient, so that they do not widen the spectrum.
  double mean_diagonal(const SparseTransposed& tangent) const {
    double sum[2] = {0, 0}, total[2];
    for (std::size_t p = 0; p < local_.size(); ++p)
      if (owned_[p])
        for (int d = 0; d < unknowns; ++d)
          if (const int e = dofs_.at(p, d); e >= 0)
            sum[0] += tangent.coeff(e, e) / (scale_[d] * scale_[d]), sum[1] += 1;
    MPI_Allreduce(sum, total, 2, MPI_DOUBLE, MPI_SUM, comm_);
    return total[1] > 0 ? total[0] / total[1] : 1.0;
  }

  // Blocks a block row: its own, and those of the particles its equations reach.
  void preallocate(Mat m, const SparseTransposed& tangent) const {
    const PetscInt first = partition_->first_node(), last = first + partition_->owned_nodes();
    std::vector<PetscInt> diagonal(std::size_t(partition_->owned_nodes()), 1), off(diagonal.size(), 0),
        blocks;
    for (PetscInt o = 0; o < partition_->owned_nodes(); ++o) {
      const PetscInt p = owned_particle_[std::size_t(o)];
      if (p < 0) continue;
      blocks.assign(1, first + o);
      for (int d = 0; d < unknowns; ++d)
        if (const int e = dofs_.at(std::size_t(p), d); e >= 0)
          for (SparseTransposed::InnerIterator it(tangent, e); it; ++it)
            blocks.push_back(node_[unknown_of_equation_[std::size_t(it.row())] / unknowns]);
      std::sort(blocks.begin(), blocks.end());
      blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
      diagonal[std::size_t(o)] = PetscInt(
          std::count_if(blocks.begin(), blocks.end(), [&](PetscInt b) { return b >= first && b < last; }));
      off[std::size_t(o)] = PetscInt(blocks.size()) - diagonal[std::size_t(o)];
    }
    MPSTOPO_PETSC(MatXAIJSetPreallocation(m, unknowns, diagonal.data(), off.data(), nullptr, nullptr));
    // A finite-kinematics tangent may reach a block its first one had as zero.
    MPSTOPO_PETSC(MatSetOption(m, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_FALSE));
  }

  // The lattice's rigid motions in the scaled unknowns (a rotation's unknown is l0 times the
  // angle), zero at the empty cells, orthonormalised: the near-null space of algebraic multigrid.
  void set_rigid_modes(Mat m) const {
    constexpr int count = Dimension == 3 ? 6 : 3;
    Vec modes[count];
    const double l0 = local_.spacing();
    for (Vec& v : modes) MPSTOPO_PETSC(VecDuplicate(x_, &v));
    PetscScalar* a[count];
    for (int k = 0; k < count; ++k) MPSTOPO_PETSC(VecGetArray(modes[k], &a[k]));
    for (PetscInt o = 0; o < partition_->owned_nodes(); ++o) {
      const PetscInt p = owned_particle_[std::size_t(o)];
      for (int k = 0; k < count; ++k) std::fill(a[k] + o * unknowns, a[k] + (o + 1) * unknowns, 0.0);
      if (p < 0) continue;
      const LatticeCell c = partition_->owned_cell(o);
      const double arm[3] = {(c.i + 0.5) * l0, (c.j + 0.5) * l0, (c.k + 0.5) * l0};
      for (int k = 0; k < count; ++k) rigid_mode<Dimension>(k, arm, l0, a[k] + o * unknowns);
    }
    for (int k = 0; k < count; ++k) MPSTOPO_PETSC(VecRestoreArray(modes[k], &a[k]));
    set_near_null_space(m, modes, count);
  }

  // By default matrix-free: the kernel's products (small kinematics: conjugate gradients on the
  // linear model's; finite: GMRES on differences of the residual) under the engine's multilevel
  // preconditioner across the ranks (engine/distributed/distributed_multilevel.h). With
  // -mpstopo_assembled: the tangent assembled (PETSc's AIJ, block size the lattice's), with PETSc's
  // algebraic multigrid (GAMG, the rigid modes its near-null space) or whatever preconditioner the
  // options name.
  void create_solver() {
    const bool finite = settings_.kinematics == Kinematics::finite;
    PetscBool assembled = PETSC_FALSE;
    MPSTOPO_PETSC(PetscOptionsGetBool(nullptr, nullptr, "-mpstopo_assembled", &assembled, nullptr));
    assembled_ = assembled;
    const PetscInt rows = partition_->owned_nodes() * unknowns;
    if (assembled_) {
      MPSTOPO_PETSC(MatCreate(comm_, &matrix_));
      MPSTOPO_PETSC(MatSetSizes(matrix_, rows, rows, PETSC_DETERMINE, PETSC_DETERMINE));
      MPSTOPO_PETSC(MatSetBlockSize(matrix_, unknowns));
      // AIJ with the block size: PETSc 3.18's algebraic multigrid builds its graph of AIJ only (a
      // BAIJ matrix, -mat_type baij, serves the other preconditioners).
      MPSTOPO_PETSC(MatSetType(matrix_, MATAIJ));
      MPSTOPO_PETSC(MatSetFromOptions(matrix_));
      assemble(x_, matrix_);
      set_rigid_modes(matrix_);
    } else {
      std::vector<float> jacobi = inverted_diagonal_blocks(local_, Kinematics::small, dofs_);
      identity_ = identity_of(jacobi);
      MPSTOPO_PETSC(MatCreateShell(comm_, rows, rows, PETSC_DETERMINE, PETSC_DETERMINE, this, &matrix_));
      MPSTOPO_PETSC(
          MatShellSetOperation(matrix_, MATOP_MULT, (void (*)(void))(&RankStatics::petsc_multiply)));
      multilevel_ = std::make_unique<DistributedMultilevel<Real, Dimension>>();
      // Finite kinematics builds it at each Newton iterate (petsc_jacobian), before any solve.
      if (!finite) build_multilevel(std::move(jacobi), true, [&](Vec v, Vec w) { multiply(v, w); });
    }

    MPSTOPO_PETSC(SNESCreate(comm_, &snes_));
    MPSTOPO_PETSC(SNESSetType(snes_, finite ? SNESNEWTONLS : SNESKSPONLY));
    MPSTOPO_PETSC(SNESSetFunction(snes_, f_, &RankStatics::petsc_function, this));
    if (finite && !assembled_) {
      // The tangent's products by central differences of the residual about each Newton iterate
      // (tangent_product), preconditioned by the multilevel preconditioner of the tangent there.
      for (Vec* v : {&base_, &trial_, &minus_}) MPSTOPO_PETSC(VecDuplicate(x_, v));
      MPSTOPO_PETSC(MatCreateShell(comm_, rows, rows, PETSC_DETERMINE, PETSC_DETERMINE, this, &jacobian_));
      MPSTOPO_PETSC(
          MatShellSetOperation(jacobian_, MATOP_MULT, (void (*)(void))(&RankStatics::petsc_tangent_product)));
      MPSTOPO_PETSC(SNESSetJacobian(snes_, jacobian_, matrix_, &RankStatics::petsc_jacobian, this));
    } else {
      MPSTOPO_PETSC(SNESSetJacobian(snes_, matrix_, matrix_, &RankStatics::petsc_jacobian, this));
    }
    // Whole Newton steps, and load increments where they fail: the engine's globalisation. A
    // backtracking line search on |F| cuts the first steps of the loaded cantilever to a tenth
    // (16 iterations against 3: the residual rises before it falls quadratically).
    SNESLineSearch line_search;
    MPSTOPO_PETSC(SNESGetLineSearch(snes_, &line_search));
    MPSTOPO_PETSC(SNESLineSearchSetType(line_search, SNESLINESEARCHBASIC));
    KSP ksp;
    PC pc;
    MPSTOPO_PETSC(SNESGetKSP(snes_, &ksp));
    MPSTOPO_PETSC(KSPSetType(ksp, finite ? KSPGMRES : KSPCG));
    MPSTOPO_PETSC(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED));
    if (finite) {
      MPSTOPO_PETSC(KSPSetPCSide(ksp, PC_RIGHT));
      MPSTOPO_PETSC(KSPGMRESSetRestart(ksp, solver_policy_for<Dimension>(settings_).gmres_restart));
    }
    // Small kinematics: the one linear solve ends at the engine's tolerance of |F_ext|; finite:
    // Newton's inner solves to the lattice's forcing term (engine/solve/solver_policy.h), and a
    // Krylov solve that stops short (a breakdown of GMRES on the differences' products near the
    // equilibrium, where they lose digits) still gives Newton its direction.
    const PetscInt limit = settings_.krylov_limit > 0 ? PetscInt(settings_.krylov_limit) : 10000;
    if (finite) {
      const SolverPolicy policy = solver_policy_for<Dimension>(settings_);
      MPSTOPO_PETSC(KSPSetTolerances(ksp, policy.forcing_min, 0, PETSC_DEFAULT,
                                     std::min<PetscInt>(limit, policy.gmres_limit)));
      MPSTOPO_PETSC(SNESSetMaxLinearSolveFailures(snes_, 1000));
    } else
      MPSTOPO_PETSC(KSPSetTolerances(ksp, 1e-30, settings_.tolerance * f_ext_, PETSC_DEFAULT, limit));
    // PETSc's own test, then the interrupt flag and the wall-clock bound, agreed by every rank.
    MPSTOPO_PETSC(KSPConvergedDefaultCreate(&convergence_));
    MPSTOPO_PETSC(KSPSetConvergenceTest(ksp, &RankStatics::petsc_converged, this, nullptr));
    MPSTOPO_PETSC(KSPGetPC(ksp, &pc));
    if (assembled_) {
      MPSTOPO_PETSC(PCSetType(pc, PCGAMG));
    } else {
      MPSTOPO_PETSC(PCSetType(pc, PCSHELL));
      MPSTOPO_PETSC(PCShellSetContext(pc, this));
      MPSTOPO_PETSC(PCShellSetApply(pc, &RankStatics::petsc_precondition));
      MPSTOPO_PETSC(PCShellSetName(pc, "mpstopo: the engine's multilevel preconditioner across the ranks"));
    }
    // The DMDA reaches the preconditioner (geometric multigrid, -pc_type mg) but not the operator.
    MPSTOPO_PETSC(KSPSetDM(ksp, partition_->dm()));
    MPSTOPO_PETSC(KSPSetDMActive(ksp, PETSC_FALSE));
    MPSTOPO_PETSC(SNESSetFromOptions(snes_));
    first_jacobian_ = true;
  }

  // The identity equations' coefficient from the inverted diagonal blocks: the mean over every
  // rank's free unknowns of 1 / (D^-1)_dd, scaled, of the stiffness's diagonal's size (an exact
  // diagonal would cost a second pass of the tangent's blocks, 1.4 s of a 1.25 x 10^5-particle
  // cube's setup).
  double identity_of(const std::vector<float>& inverted) const {
    double sum[2] = {0, 0}, total[2];
    for (std::size_t p = 0; p < local_.size(); ++p)
      if (owned_[p])
        for (int d = 0; d < unknowns; ++d)
          if (dofs_.at(p, d) >= 0) {
            const double inverse =
                inverted[std::size_t(unknowns * unknowns) * p + std::size_t(unknowns * d + d)];
            if (inverse > 0) sum[0] += 1 / (inverse * scale_[d] * scale_[d]), sum[1] += 1;
          }
    MPI_Allreduce(sum, total, 2, MPI_DOUBLE, MPI_SUM, comm_);
    return total[1] > 0 ? total[0] / total[1] : 1.0;
  }

  static PetscErrorCode petsc_converged(KSP ksp, PetscInt it, PetscReal norm, KSPConvergedReason* reason,
                                        void* self) {
    auto& s = *static_cast<RankStatics*>(self);
    PetscCall(KSPConvergedDefault(ksp, it, norm, reason, s.convergence_));
    // 2: interrupted, 1: out of time, on any rank.
    int mine = s.budget_.interrupted() ? 2 : s.budget_.out_of_time() ? 1 : 0, any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, s.comm_);
    if (any && !s.stopped_) {
      s.stopped_ = true;
      s.stop_reason_ = any == 2 ? "interrupted"
                                : "reached max_seconds (" + std::to_string(s.settings_.max_seconds) + " s)";
    }
    if (s.stopped_) *reason = KSP_DIVERGED_ITS;
    return 0;
  }

  static PetscErrorCode petsc_multiply(Mat m, Vec x, Vec y) {
    return guarded([&] {
      void* self;
      MPSTOPO_PETSC(MatShellGetContext(m, &self));
      static_cast<RankStatics*>(self)->multiply(x, y);
    });
  }
  static PetscErrorCode petsc_tangent_product(Mat m, Vec v, Vec w) {
    return guarded([&] {
      void* self;
      MPSTOPO_PETSC(MatShellGetContext(m, &self));
      static_cast<RankStatics*>(self)->tangent_product(v, w);
    });
  }
  static PetscErrorCode petsc_precondition(PC pc, Vec r, Vec z) {
    return guarded([&] {
      void* self;
      MPSTOPO_PETSC(PCShellGetContext(pc, &self));
      static_cast<RankStatics*>(self)->precondition(r, z);
    });
  }
  static PetscErrorCode petsc_function(SNES, Vec x, Vec f, void* self) {
    return guarded([&] { static_cast<RankStatics*>(self)->evaluate_residual(x, f); });
  }
  static PetscErrorCode petsc_jacobian(SNES, Vec x, Mat j, Mat p, void* self) {
    auto& s = *static_cast<RankStatics*>(self);
    return guarded([&] {
      if (j != p && !s.stopped_) {
        // The differences' base point moves to x, and the preconditioner to the tangent there
        // (its diagonal blocks exact, its coarse matrix probed with the differences' products).
        MPSTOPO_PETSC(VecCopy(x, s.base_));
        s.scatter_state(x);
        s.build_multilevel(inverted_diagonal_blocks(s.local_, Kinematics::finite, s.dofs_), false,
                           [j](Vec v, Vec w) { MPSTOPO_PETSC(MatMult(j, v, w)); });
      }
      // Small kinematics: the stiffness is constant, and assembled before the solve.
      if (s.assembled_ && s.settings_.kinematics == Kinematics::finite && !s.first_jacobian_)
        s.assemble(x, p);
      s.first_jacobian_ = false;
    });
  }

  const StaticSettings& settings_;
  MPI_Comm comm_;
  const bool keeps_whole_;
  ReferenceColumns<Real, Dimension> reference_;  // of the whole body, on the rank that keeps it
  SolveBudget budget_;                           // the interrupt flag and max_seconds, polled every iteration
  void* convergence_ = nullptr;                  // PETSc's default test's context
  bool stopped_ = false;
  std::string stop_reason_;
  double scale_[unknowns];
  const LatticePartition* partition_;
  Body<Real, Dimension> local_;
  std::vector<std::int32_t> source_;              // a local particle's index in the whole body
  std::vector<PetscInt> node_;                    // its global node
  std::vector<bool> owned_;                       // in this rank's box
  std::vector<PetscInt> owned_particle_;          // by owned box position: local particle, -1 for none
  DofMap<Dimension> dofs_;                        // the local body's equations (its tangent's numbering)
  std::vector<std::size_t> unknown_of_equation_;  // equation -> p * unknowns + d
  double f_ext_ = 0, lambda_ = 1, identity_ = 0, free_norm2_ = 0, assembly_seconds_ = 0;
  bool preallocated_ = false, first_jacobian_ = true;
  Vec x_ = nullptr, f_ = nullptr, x_local_ = nullptr;
  Vec base_ = nullptr, trial_ = nullptr, minus_ = nullptr;  // the tangent's differences: x_k, x_k +- h v
  VecScatter scatter_ = nullptr;
  Mat matrix_ = nullptr, jacobian_ = nullptr;
  SNES snes_ = nullptr;
  bool assembled_ = false;
  std::unique_ptr<DistributedMultilevel<Real, Dimension>> multilevel_;
};

}  // namespace

template <class Real, int Dimension>
StaticResult solve_static_petsc(Body<Real, Dimension>& body, const StaticSettings& settings, MPI_Comm comm,
                                const LatticePartition* partition, RankOutcome* outcome) {
  validate(settings);
  const auto start = Clock::now();
  StaticResult result;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  // Refused before any partition: the body is left as it was, and rank 0 owns it whole.
  const auto refuse = [&](std::string why) {
    result.failure = std::move(why);
    if (outcome) {
      outcome->owned.clear();
      outcome->stability_limit.reset();
      if (rank == 0)
        for (std::size_t p = 0; p < body.size(); ++p) outcome->owned.push_back(p);
    }
    return result;
  };
  if (settings.method != StaticMethod::newton)
    return refuse("the PETSc backend solves by Newton's method ([solver] method = \"newton\")");
  // The tangent's products are differences of the forces: in single precision they keep too few
  // digits (a 3D cantilever at PL^2/EI = 3 ran 325 Newton iterations and did not converge).
  if (std::is_same_v<Real, float> && settings.kinematics == Kinematics::finite)
    return refuse(
        "the PETSc backend solves finite kinematics in double precision only ([solver] precision = "
        "\"double\"): the tangent's differences of single-precision forces lose their digits");
  // A piece no support holds has no unique equilibrium: a question about the whole body, which
  // rank 0 holds; its answer goes to every rank.
  std::string why = rank == 0 ? unsupported_piece(body) : std::string();
  unsigned long long length = why.size();
  MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, 0, comm);
  why.resize(std::size_t(length));
  MPI_Bcast(why.data(), int(length), MPI_CHAR, 0, comm);
  if (!why.empty()) return refuse(std::move(why));
  std::unique_ptr<LatticePartition> own;
  if (!partition) {
    // Every rank holds the whole body: the boxes from its cells.
    LatticeCell lo, hi;
    cell_bounds(body, lo, hi);
    own = std::make_unique<LatticePartition>(comm, Dimension, lo, hi, ParticleFlags<Dimension>::dofs,
                                             body.stencil().reach());
    partition = own.get();
  }
  {
    RankStatics<Real, Dimension> statics(body, settings, comm, *partition, rank == 0);
    // The stability limit of the reference body first, before the solve's vectors exist, so that
    // it does not add to the peak of memory; not counted in the solve's time (the engine's is
    // estimated outside its solve too, the summary's "other").
    const auto estimate_start = Clock::now();
    const double limit = statics.stability_limit();
    const double estimate_seconds = seconds_since(estimate_start);
    result = statics.solve();
    statics.release_solver();
    std::vector<std::size_t> owned;
    statics.deliver(body, owned);
    result.wall_seconds = seconds_since(start) - estimate_seconds;
    if (outcome) outcome->owned = std::move(owned), outcome->stability_limit = limit;
  }
  return result;
}

template StaticResult solve_static_petsc(Body<float, 2>&, const StaticSettings&, MPI_Comm,
                                         const LatticePartition*, RankOutcome*);
template StaticResult solve_static_petsc(Body<double, 2>&, const StaticSettings&, MPI_Comm,
                                         const LatticePartition*, RankOutcome*);
template StaticResult solve_static_petsc(Body<float, 3>&, const StaticSettings&, MPI_Comm,
                                         const LatticePartition*, RankOutcome*);
template StaticResult solve_static_petsc(Body<double, 3>&, const StaticSettings&, MPI_Comm,
                                         const LatticePartition*, RankOutcome*);

}  // namespace mpstopo::distributed
