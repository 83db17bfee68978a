// Whole 3D designs: a cantilever of 2n x n x n cells (l0 = 5 mm) held at its back face and loaded
// down along the lower edge of its free end, optimised to mass ratio 0.3 with small kinematics and
// a length scale of 3/40 of the shortest side (the automatic one) or two cells if that is more, as
// `mpstopo optimize` runs it but without its files. One iteration each. Counters as design/...
// (bench/bench_designs.cpp): stages, the final compliance, and where a stage's time goes, in ms a stage; the
// process's peak resident memory a cell of the full domain. n = 32 (65 536 cells) and 64 (524 288) only with
// MPSTOPO_BENCH_LONG=1.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "bench/long_runs.h"
#include "bench/stage_counters.h"
#include "engine/model/conditions_3d.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"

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
    Body3<double> body(m, l0, 2.0, SurfaceCorrection::directional);
    body.fill({0, 0, 0, length, side, side});
    body.rebuild_bonds();
    fix(body, Box3{0, 0, 0, l0, side, side});
    apply_force(body, Box3{length - l0, 0, 0, length, l0, side}, {0, -2e4, 0});
    const DesignDomain domain(body, {});
    domain.mark_frozen(body);
    bench::StageSums sums;
    const StageObserver<double, 3> observer = [&sums](const StageRecord& rec, const Body3<double>&) {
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

const bool registered = [] {
  auto* b = benchmark::RegisterBenchmark("design3d/cantilever / small", design3d);
  b->ArgName("n")->Arg(16);
  if (long_runs()) b->Arg(32)->Arg(64);
  b->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  return true;
}();

}  // namespace
