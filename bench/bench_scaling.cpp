// How the static solve scales with the particle count: the cantilever of
// scenes/cantilever_160x100.toml with its spacing divided by 1, 2, 4 and 8 (1.6 x 10^4 to 10^6
// particles, the same body and load), solved from rest to 1e-6 of the load. One iteration each:
// the wall time of one solve is what counts. Counters: Krylov iterations, the load-point
// deflection (which converges with the resolution), and seconds per million particles.
#include <benchmark/benchmark.h>

#include <string>

#include "bench/long_runs.h"
#include "bench/refined_cantilever.h"
#include "engine/io/scene_setup.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/static_solver.h"

using namespace mpstopo;

namespace {

void solve_from_rest(benchmark::State& state, Kinematics kinematics, LinearSolver linear) {
  const Scene s = refined_cantilever(int(state.range(0)), kinematics);
  const Body<double, 2> start = build_body<double>(s);
  StaticSettings ss;
  ss.kinematics = kinematics;
  ss.linear_solver = linear;
  ss.tolerance = 1e-6;
  ss.max_seconds = 1800;
  for (auto _ : state) {
    state.PauseTiming();
    Body<double, 2> body = start;
    state.ResumeTiming();
    const StaticResult r = solve_static(body, ss);
    state.PauseTiming();
    state.counters["particles"] = double(body.size());
    state.counters["newton"] = double(r.iterations);
    state.counters["krylov"] = double(r.krylov_iterations);
    state.counters["residual"] = r.residual;
    state.counters["s_per_Mparticle"] = r.wall_seconds / (double(body.size()) * 1e-6);
    const auto probes = select_probes(s, body);
    if (!probes.empty()) state.counters["load_uy"] = probe_displacement(body, probes[0])[1];
    if (!r.converged) state.SkipWithError(("not converged: " + r.failure).c_str());
    state.ResumeTiming();
  }
}

// Block Jacobi alone at 10^6 particles takes minutes: only with MPSTOPO_BENCH_LONG=1.
const bool registered = [] {
  const auto add = [](const char* name, Kinematics kinematics, LinearSolver linear, int largest) {
    auto* b = benchmark::RegisterBenchmark(name, solve_from_rest, kinematics, linear);
    b->ArgName("refinement");
    for (int r = 1; r <= largest; r *= 2) b->Arg(r);
    b->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  };
  add("solve_from_rest/scaling / small / auto", Kinematics::small, LinearSolver::automatic, 8);
  add("solve_from_rest/scaling / finite / auto", Kinematics::finite, LinearSolver::automatic, 8);
  add("solve_from_rest/scaling / small / block_jacobi", Kinematics::small, LinearSolver::block_jacobi,
      long_runs() ? 8 : 4);
  return true;
}();

}  // namespace
