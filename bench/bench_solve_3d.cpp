// The static solve of a cube on the cubic lattice from rest to 1e-6 of the load, small and finite
// kinematics:
// n x n x n particles, l0 = 1 cm, the face x < l0 held, a shear load on the far face (what
// docs/SCALING.md and the README's "Three dimensions" report). One iteration each. Counters: the
// conjugate-gradient iterations, seconds per million particles, and the process's peak resident
// memory per particle so far (VmHWM: the sizes run from small to large, so it is the largest
// solve's). 100^3 only with MPSTOPO_BENCH_LONG=1, and 160^3 (4.1 million particles, about 5 GB,
// small kinematics) only with MPSTOPO_BENCH_LONG=2.
#include <benchmark/benchmark.h>

#include <fstream>
#include <string>
#include <utility>

#include "bench/long_runs.h"
#include "bench/stage_counters.h"
#include "engine/model/conditions.h"
#include "engine/solve/static_solver.h"

using namespace mpstopo;

namespace {

void solve_cube(benchmark::State& state, Kinematics kinematics) {
  const int n = int(state.range(0));
  const double l0 = 0.01, side = n * l0;
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  for (auto _ : state) {
    state.PauseTiming();
    Body<double, 3> body(m, l0, 2.0, SurfaceCorrection::directional);
    body.fill({0, 0, 0, side, side, side});
    body.rebuild_bonds();
    fix(body, Box<3>{0, 0, 0, l0, side, side});
    apply_force(body, Box<3>{side - l0, 0, 0, side, side, side}, {0, -1e6, 0});
    StaticSettings s;
    s.kinematics = kinematics;
    s.tolerance = 1e-6;
    state.ResumeTiming();
    const StaticResult r = solve_static(body, s);
    state.PauseTiming();
    state.counters["particles"] = double(body.size());
    state.counters["newton"] = double(r.iterations);
    state.counters["krylov"] = double(r.krylov_iterations);
    state.counters["setup_s"] = r.setup_seconds;
    state.counters["s_per_Mparticle"] = r.wall_seconds / (double(body.size()) * 1e-6);
    state.counters["peak_bytes_per_particle"] = bench::peak_resident_bytes() / double(body.size());
    if (!r.converged) state.SkipWithError(("not converged: " + r.failure).c_str());
    state.ResumeTiming();
  }
}

const bool registered = [] {
  for (const auto& [name, kinematics] :
       {std::pair{"solve3d_from_rest/cube / small / auto", Kinematics::small},
        std::pair{"solve3d_from_rest/cube / finite / auto", Kinematics::finite}}) {
    auto* b = benchmark::RegisterBenchmark(name, solve_cube, kinematics);
    b->ArgName("side")->Arg(25)->Arg(50);
    if (long_runs()) b->Arg(100);
    if (largest_runs() && kinematics == Kinematics::small) b->Arg(160);
    b->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  }
  return true;
}();

}  // namespace
