// How the static solve scales with the particle count: the cantilever of
// scenes/cantilever_160x100.toml with its spacing divided by 1, 2, 4 and 8 (1.6 x 10^4 to 10^6
// particles, the same body and load), solved from rest to 1e-6 of the load. One iteration each:
// the wall time of one solve is what counts. Counters: Krylov iterations, the load-point
// deflection (which converges with the resolution), and seconds per million particles.
#include <benchmark/benchmark.h>

#include <string>

#include "bench/refined_cantilever.h"
#include "engine/io/scene_setup.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/static_solver.h"

using namespace mpstopo;

namespace {

void solve_from_rest(benchmark::State& state, Kinematics kinematics, LinearSolver linear) {
  const Scene s = refined_cantilever(int(state.range(0)), kinematics);
  const Body<double> start = build_body<double>(s);
  StaticSettings ss;
  ss.kinematics = kinematics;
  ss.linear_solver = linear;
  ss.tolerance = 1e-6;
  ss.max_seconds = 1800;
  for (auto _ : state) {
    state.PauseTiming();
    Body<double> body = start;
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

}  // namespace

#define SCALING(name, ...)                              \
  BENCHMARK_CAPTURE(solve_from_rest, name, __VA_ARGS__) \
      ->ArgName("refinement")                           \
      ->Arg(1)                                          \
      ->Arg(2)                                          \
      ->Arg(4)                                          \
      ->Arg(8)                                          \
      ->Unit(benchmark::kSecond)                        \
      ->Iterations(1)                                   \
      ->UseRealTime()

SCALING(scaling / small / auto, Kinematics::small, LinearSolver::automatic);
SCALING(scaling / finite / auto, Kinematics::finite, LinearSolver::automatic);
SCALING(scaling / small / matrix_free, Kinematics::small, LinearSolver::matrix_free);
