// Whole 3D designs: a cantilever of 2n x n x n cells (l0 = 5 mm) held at its back face and loaded
// down along the lower edge of its free end, optimised to mass ratio 0.3 with small kinematics and
// a length scale of 3/40 of the shortest side (the automatic one) or two cells if that is more, as
// `mpstopo optimize` runs it but without its files. One iteration each. Counters as design/...
// (bench/bench_designs.cpp): stages, the final compliance, and where a stage's time goes, in ms a stage; the
// process's peak resident memory a cell of the full domain. n = 32 (65 536 cells) and 64 (524 288) only with
// MPSTOPO_BENCH_LONG=1.
// simp3d/...: the 3D SIMP reference (tools/reference/simp.h) on the same cantilever, 2n x n x n
// bricks, volume 0.3, the same filter radius in elements, the nodes of the back face clamped and
// the load on the free end's lower edge; its CHOLMOD on one BLAS thread as mpstopo's direct solves.
// n = 16; 32 with MPSTOPO_BENCH_LONG=1. simp3d_iterations/...: its first three iterations only, for
// the time of an iteration where the whole run is out of reach: n = 16; 32 and 64 (1.6 million
// unknowns) with MPSTOPO_BENCH_LONG=1.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <exception>

#include "bench/long_runs.h"
#include "bench/stage_counters.h"
#include "engine/model/conditions.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/blas_threads.h"
#include "tools/reference/simp.h"

using namespace mpstopo;

namespace {

void design3d(benchmark::State& state) {
  const int n = int(state.range(0));
  const double l0 = 0.005, length = 2 * n * l0, side = n * l0;
  Material m;
  m.young_modulus = 200e9;
  m.poisson_ratio = 0.3;
  m.density = 7850;
  OptimizeSettings o;
  o.rule.target_mass_ratio = 0.3;
  // The automatic length scale, but at least two cells (below 1.5 cells there is no filter, and the
  // rule without one does not settle on the target in 3D: measured at n = 16, 200 stages).
  o.rule.filter_radius = std::max(2 * l0, 0.075 * side);
  StaticSettings solver;
  solver.kinematics = Kinematics::small;
  solver.tolerance = 1e-6;
  for (auto _ : state) {
    state.PauseTiming();
    Body<double, 3> body(m, l0, 2.0, SurfaceCorrection::directional);
    body.fill({0, 0, 0, length, side, side});
    body.rebuild_bonds();
    fix(body, Box<3>{0, 0, 0, l0, side, side});
    apply_force(body, Box<3>{length - l0, 0, 0, length, l0, side}, {0, -2e4, 0});
    const DesignDomain domain(body, {});
    domain.mark_frozen(body);
    bench::StageSums sums;
    const StageObserver<double, 3> observer = [&sums](const StageRecord& rec, const Body<double, 3>&) {
      sums.add(rec);
    };
    const double cells = double(body.size());
    state.ResumeTiming();
    Optimizer<double, 3> run(body, domain, o, solver, observer);
    while (!run.finished()) run.apply(run.plan());
    state.PauseTiming();
    const OptimizeResult& r = run.result();
    sums.set_counters(state, r);
    state.counters["cells"] = cells;
    state.counters["mass_ratio"] = r.design.mass_ratio;
    state.counters["compliance"] = r.design.compliance;
    state.counters["filter_cells"] = run.filter_radius() / l0;
    state.counters["peak_bytes_per_cell"] = bench::peak_resident_bytes() / cells;
    if (!r.converged) state.SkipWithError(r.stop_reason.c_str());
    state.ResumeTiming();
  }
}

// The SIMP reference's problem for the 2n x n x n cantilever.
reference::SimpProblem<3> simp_cantilever(int n) {
  reference::SimpProblem<3> p;
  p.nx = 2 * n, p.ny = n, p.nz = n;
  p.volume_fraction = 0.3;
  p.filter_radius = std::max(2.0, 0.075 * n);
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j) p.clamped_nodes.push_back({0, j, k});
  for (int k = 0; k <= n; ++k)
    p.point_loads.push_back({{2 * n, 0, k}, {0, (k == 0 || k == n ? -0.5 : -1.0) / n, 0}});
  return p;
}

// The whole SIMP design, or with `iterations` > 0 only that many of its iterations (their time, where
// the whole run would take hours: each iteration factorises the stiffness anew).
void simp3d(benchmark::State& state, int iterations) {
  limit_blas_to_one_thread();
  reference::SimpProblem<3> p = simp_cantilever(int(state.range(0)));
  if (iterations > 0) p.max_iterations = iterations;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    reference::SimpResult r;
    try {
      r = reference::solve_simp(p);
    } catch (const std::exception& e) {  // at 128 x 64 x 64 CHOLMOD runs out of memory
      state.SkipWithError(e.what());
      break;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.PauseTiming();
    state.counters["cells"] = double(p.nx) * p.ny * p.nz;
    state.counters["iterations"] = r.iterations;
    state.counters["grey_compliance"] = r.compliance;
    state.counters["ms_per_iteration"] = 1e3 * seconds / std::max(1, r.iterations);
    state.counters["peak_bytes_per_cell"] = bench::peak_resident_bytes() / (double(p.nx) * p.ny * p.nz);
    state.ResumeTiming();
  }
}

const bool registered = [] {
  auto* b = benchmark::RegisterBenchmark("design3d/cantilever / small", design3d);
  b->ArgName("n")->Arg(16);
  if (long_runs()) b->Arg(32)->Arg(64);
  b->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  auto* reference = benchmark::RegisterBenchmark("simp3d/cantilever", simp3d, 0);
  reference->ArgName("n")->Arg(16);
  if (long_runs()) reference->Arg(32);
  reference->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  // Three iterations: the time of one at the sizes where the whole run is out of reach.
  auto* iterations = benchmark::RegisterBenchmark("simp3d_iterations/cantilever", simp3d, 3);
  iterations->ArgName("n")->Arg(16);
  if (long_runs()) iterations->Arg(32)->Arg(64);
  iterations->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  return true;
}();

}  // namespace
