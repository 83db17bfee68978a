// The static solver's thresholds on each lattice, named in one place: what linear_solver = "auto"
// factorises, the inexact Newton step's forcing terms, the Krylov limits, when a preconditioner
// is stale, the aggregates of the preconditioners, and what a particle costs in memory. Each is a
// measured choice (the measurements in docs/SCALING.md and the CHANGELOG); where the two lattices
// differ, they were measured apart and have not yet been brought to one value.
#pragma once

namespace mpstopo {

struct SolverPolicy {
  // "auto": a factorisation of the tangent up to this many free unknowns, by kinematics (-1:
  // never), the Krylov solves above. Square lattice: under finite kinematics a 40 x 20 cantilever's
  // design (2 520 unknowns) took 4.6 s directly against 16 s by GMRES; small kinematics is always
  // iterative. Cubic lattice: the torsion bar's 19 000 unknowns took 2.9 s and 0.64 GB directly,
  // 0.2 s and 0.03 GB matrix-free, and below 3 000 the factorisation is as quick; finite
  // kinematics' LU is quick below 30 000, where GMRES needs many iterations a step.
  int direct_below_small;
  int direct_below_finite;
  // A single-precision body's Krylov solves run on the assembled tangent (in double) with its
  // diagonal blocks, instead of on the kernel's float products. Square lattice: no, the small
  // model's float products serve its conjugate gradients, and finite kinematics (whose central
  // differences need double precision) is factorised. Cubic lattice: yes, float products floor the
  // Krylov residual near float's resolution.
  bool single_precision_assembled;
  // A multilevel Krylov step ("auto") that fails falls back to factorising the tangent of its
  // iterate, on bodies of at most this many free unknowns (-1: any). Square lattice: any; at
  // Poisson's ratio 0.49999 the preconditioner stalls at 0.99 of the residual and the fallback
  // solves it. Cubic lattice: none; a nearly incompressible (0.49999) cantilever of 5 460
  // particles under finite kinematics still failed after two fallbacks (4 min 43 s), and the
  // cubic lattice's LU is what memory forbids above direct_below_finite.
  int fallback_direct_limit;
  // The Krylov tolerance of an inexact Newton step (finite kinematics): 0.1 target / |residual|,
  // held within [forcing_min, forcing_max]. On the square lattice 1e-3 against 1e-4 gave the same
  // Newton iterations with 20 % fewer GMRES iterations (160 x 100 cantilever) and 35 % less time
  // (large deflections); 1e-2 cost an extra Newton iteration.
  double forcing_min;
  double forcing_max;
  // A step whose Krylov solve stops short of its tolerance is still taken up to this true
  // relative residual (inexact Newton converges for any forcing term below one): central
  // differences of the kernel stall GMRES near 2e-3 on large deflections.
  double acceptable_forcing;
  // Krylov iterations a solve (GMRES under the multilevel preconditioner: gmres_limit), and the
  // GMRES restart.
  int krylov_limit;
  int gmres_limit;
  int gmres_restart;
  // A preconditioner is stale, rebuilt at the next iterate, once a solve needs more than
  // stale_factor times the Krylov iterations of the first solve it served, and more than
  // stale_minimum.
  int stale_factor;
  int stale_minimum;
  // Lattice cells an aggregate side of the preconditioners' coarse space. The cubic lattice's
  // preconditioner takes the larger side where aggregate_block's would give more than
  // coarse_direct_limit coarse unknowns, and factorises its coarse matrix up to that many
  // (inverting it by a V-cycle above); at 160^3 particles 4^3 cells and the V-cycle took 139 s,
  // 5^3 118 s, 6^3 126 s. The square lattice's hierarchy has no such switch (its
  // large_aggregate_block is its aggregate_block, and its coarse matrix is factorised only where
  // it is small enough to be the V-cycle's coarsest level, HierarchySettings::coarsest_dofs).
  int aggregate_block;
  int large_aggregate_block;
  int coarse_direct_limit;
  // A finite-kinematics solve from a warm start whose Newton steps fail continues from the warm
  // start (R(q) - (1 - t) R(q_warm) = 0, t from 0 to 1) before load steps from the reference.
  // Square lattice: the 320 x 200 cantilever's finite design took 11.6 s this way, 193 s by load
  // steps. Cubic lattice: off, by measurement: on a 24 x 12 x 4 cantilever's finite design
  // (scenes/3d/design_cantilever.toml cut to 0.12 x 0.06 x 0.02 m with a 2 MN tip load) the five
  // stages that restart from the reference took 22 to 35 Newton iterations each; continued from
  // the warm start one converged in 157 and four failed at the step floor after 95 to 155, then
  // restarted anyway (the same design in 820 Newton iterations against 286).
  bool continue_from_warm_start;
  // A finite-kinematics solve from a warm start that still fails then takes pseudo-transient
  // continuation steps from it, (K + shift diag|K|) dq = R, from pseudo_transient_shift down as the
  // residual falls (engine/solve/static_solver.cpp), where its steps are direct, before load steps
  // from the reference. Cubic lattice, the cantilever above (scenes/3d/hard/finite_cantilever.toml):
  // five stages restarted from the reference, 286 Newton iterations and 35.8 s; with it (and the
  // rigid births below) none, the same design, in 300 iterations and 32.6 s; none either for a
  // first shift of 0.03 to 0.3 (286 to 311 iterations), one at 0.01. Square lattice: the same rule
  // after its continuation; no design measured there reaches it.
  bool pseudo_transient_from_warm_start;
  double pseudo_transient_shift;
  // Under finite kinematics the optimiser starts a born particle where its neighbours' rigid
  // motions carry its cell (BirthStart::rigid, engine/optimize/topology_change.h), not at their
  // mean. Cubic lattice: yes; with the pseudo-transient continuation the cantilever above had
  // no stage restart from the reference (300 Newton iterations, 32.6 s), with the mean two
  // (395, 40.2 s); 3d/case2_1 61 iterations against 65, the same design. Square lattice: no;
  // scenes/case2_3.toml's stage 19 failed its warm start with it (161 Newton iterations against
  // 4): the particle rotation is not the continuum's near a surface, and carrying a birth by it
  // can be worse than the mean.
  bool rigid_births;
  // Peak resident memory of a small-kinematics static solve, bytes a particle: a lower bound the
  // scene reader checks a domain against before anything is allocated.
  double bytes_per_particle;
};

template <int Dimension>
inline constexpr SolverPolicy solver_policy = {
    .direct_below_small = -1,
    .direct_below_finite = 3000,
    .single_precision_assembled = false,
    .fallback_direct_limit = -1,
    .forcing_min = 1e-3,
    .forcing_max = 1e-3,
    .acceptable_forcing = 1e-2,
    .krylov_limit = 50000,
    .gmres_limit = 400,
    .gmres_restart = 80,
    .stale_factor = 2,
    .stale_minimum = 30,
    .aggregate_block = 4,
    .large_aggregate_block = 4,
    .coarse_direct_limit = 0,
    .continue_from_warm_start = true,
    .pseudo_transient_from_warm_start = true,
    .pseudo_transient_shift = 0.1,
    .rigid_births = false,
    .bytes_per_particle = 430,
};

template <>
inline constexpr SolverPolicy solver_policy<3> = {
    .direct_below_small = 3000,
    .direct_below_finite = 30000,
    .single_precision_assembled = true,
    .fallback_direct_limit = 0,
    .forcing_min = 1e-3,
    .forcing_max = 1e-2,
    .acceptable_forcing = 1e-2,
    .krylov_limit = 20000,
    .gmres_limit = 20000,
    .gmres_restart = 40,
    .stale_factor = 2,
    .stale_minimum = 30,
    .aggregate_block = 4,
    .large_aggregate_block = 5,
    .coarse_direct_limit = 30000,
    .continue_from_warm_start = false,
    .pseudo_transient_from_warm_start = true,
    .pseudo_transient_shift = 0.1,
    .rigid_births = true,
    .bytes_per_particle = 1400,
};

}  // namespace mpstopo
