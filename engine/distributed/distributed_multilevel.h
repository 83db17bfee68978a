// The engine's multilevel preconditioner (engine/solve/multilevel_preconditioner.h) across the
// ranks of the distributed solve:
//
//   M^-1 r = D^-1 r + P B_c P^T r,   A_c = P^T A P
//
// D: the diagonal blocks of the stiffness, a particle's own, each rank those of its particles. P:
// the rigid modes of aggregates, the face-connected parts of B-cell blocks cut at the ranks' box
// edges (so that every aggregate is one rank's); A_c: found by probing, as the engine does, with
// products of the whole distributed operator on the modes of every aggregate of one colour (the
// colours of the blocks' positions along each axis, and of the parts of a block), each rank's rows
// of A_c from its own particles; the one exchange is the aggregates' labels of the halo. B_c: one
// application of a PETSc preconditioner on A_c (a distributed matrix of the lattice's block size),
// by default PETSc's algebraic multigrid with the coarse problem's rigid modes as its near-null
// space; the options with the prefix -mpstopo_coarse_ change it (-mpstopo_coarse_pc_type lu on
// one rank factorises A_c, as the engine does up to 30 000 coarse unknowns).
//
// Additive, and symmetric when B_c is: conjugate gradients stay valid.
#pragma once

#include <petscksp.h>

#include <array>
#include <functional>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/dof_map.h"

namespace mpstopo::distributed {

class LatticePartition;

template <class Real, int Dimension>
class DistributedMultilevel {
 public:
  static constexpr int unknowns = ParticleFlags<Dimension>::dofs;
  static constexpr int modes = Dimension == 3 ? 6 : 3;

  // What the rank knows: its particles and halo (rank_body, with its equations `dofs`), which
  // of them are its own, the partition, the unknowns' scaling.
  struct Rank {
    const Body<Real, Dimension>* body;
    const DofMap<Dimension>* dofs;
    const std::vector<bool>* owned;
    const LatticePartition* partition;
    const double* scale;
    double identity;  // the coefficient of the identity equations (held unknowns, empty cells)
    MPI_Comm comm;
    // The aggregates' rigid modes about the particles' positions in the body's state at build()
    // (the tangent at a Newton iterate of a large deflection, whose rigid motions are those of the
    // deformed body), or about the reference positions (the linear stiffness).
    bool deformed = false;
  };
  // multiply(v, w): w = A v over all ranks; to_local(v, out): the global vector's values at the
  // rank's particles (halo included), out[p * unknowns + d]. Both collective.
  using Multiply = std::function<void(Vec, Vec)>;
  using ToLocal = std::function<void(Vec, std::vector<double>&)>;

  DistributedMultilevel() = default;
  ~DistributedMultilevel();
  DistributedMultilevel(const DistributedMultilevel&) = delete;
  DistributedMultilevel& operator=(const DistributedMultilevel&) = delete;

  // block: the aggregates' side in cells; jacobi: the inverted diagonal blocks of the rank body's
  // particles (inverted_diagonal_blocks of engine/solve/multilevel_preconditioner.h); symmetric:
  // whether A is (A_c is then made exactly symmetric); layout: a global vector of the system.
  // Builds anew when called again (the tangent at a new Newton iterate).
  void build(const Rank& rank, int block, std::vector<float> jacobi, bool symmetric, Vec layout,
             const Multiply& multiply, const ToLocal& to_local);

  void apply(Vec r, Vec z) const;

 private:
  void release();
  void aggregate(int block);
  void probe(Vec layout, const Multiply& multiply, const ToLocal& to_local);
  // Rigid mode `mode` of the aggregate of owned particle p, at p, zero at its held unknowns.
  void mode_at(std::size_t p, int mode, double* out) const;

  Rank rank_{};
  std::vector<float> jacobi_;            // inverted diagonal blocks of the rank body's particles
  std::vector<std::int32_t> aggregate_;  // per rank-body particle: the rank's aggregate, -1 if none
  std::vector<PetscInt> offset_;         // per rank-body particle: its owned box position, -1 in the halo
  std::vector<std::array<double, 3>> position_;  // per rank-body particle: where its modes are taken
  std::vector<std::array<double, 3>> centroid_;  // per own aggregate
  std::vector<int> colour_;                      // per own aggregate
  int colours_ = 0;
  bool symmetric_ = true;
  PetscInt first_aggregate_ = 0;
  Mat coarse_ = nullptr;
  KSP coarse_solver_ = nullptr;
  Vec rc_ = nullptr, yc_ = nullptr;
};

}  // namespace mpstopo::distributed
