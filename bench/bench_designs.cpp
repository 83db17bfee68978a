// Whole designs as the resolution grows, and the SIMP reference beside them: the cantilever of
// scenes/cantilever_160x100.toml at 160 x 100 to 1280 x 800 cells (bench/refined_cantilever.h),
// to mass ratio 0.5. One iteration each: a design takes seconds to minutes.
//
// design/...: the optimiser's own API, as `mpstopo optimize` runs it but without its files.
//   Counters: stages; the compliance F.u of the final design as the particle model solves it
//   (`compliance`) and as bilinear elements on the cells solve it (`fe_compliance`, the
//   reference's own evaluation, tools/reference/simp.h, so that both methods are measured the
//   same way); and where a stage's time goes, in ms a stage (StageTimes: stresses, rule,
//   compaction, cleanup, solve_setup, solve_rest) and the Krylov iterations of a stage's solve.
//   `threads`: TBB's limit.
// simp/...: the SIMP reference (tools/reference/simp.h, filter radius 3 elements) on the same
//   mesh, its grey design rounded to 0/1 at the same volume and evaluated by the same elements.
// The longest runs only with MPSTOPO_BENCH_LONG=1 (below).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <string>

#include "bench/long_runs.h"
#include "bench/refined_cantilever.h"
#include "bench/stage_counters.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/blas_threads.h"
#include "tools/reference/simp.h"

using namespace mpstopo;

namespace {

// The cells of the cantilever's design domain as elements of unit size: the particle at lattice
// cell (i, j) is element (i, j), the clamp is the nodes of x = 0 (the particles at i < 0 are the
// scene's clamp) and the unit load acts at the middle node of the right edge.
reference::SimpProblem<2> element_problem(int refinement) {
  reference::SimpProblem<2> p;
  p.nx = 160 * refinement;
  p.ny = 100 * refinement;
  for (int j = 0; j <= p.ny; ++j) p.clamped_nodes.push_back({0, j});
  p.point_loads.push_back({{p.nx, p.ny / 2}, {0.0, -1.0}});
  return p;
}

double element_compliance(const reference::SimpProblem<2>& p, const Body<double, 2>& body) {
  std::vector<bool> solid(std::size_t(p.nx) * std::size_t(p.ny), false);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const int i = body.particles.i[q], j = body.particles.j[q];
    if (i >= 0 && i < p.nx && j >= 0 && j < p.ny)
      solid[std::size_t(j) * std::size_t(p.nx) + std::size_t(i)] = true;
  }
  return reference::design_compliance(p, reference::attached_to_clamp(p, solid));
}

void design(benchmark::State& state, Kinematics kinematics) {
  const int refinement = int(state.range(0));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(1)));
  const Scene s = refined_cantilever(refinement, kinematics);
  const StaticSettings solver = s.solver.statics;
  for (auto _ : state) {
    Body<double, 2> body = build_body<double>(s);
    const OptimizeSettings& o = optimize_settings_of(s);
    const DesignDomain domain(body, o.frozen);
    bench::StageSums sums;
    const StageObserver<double> observer = [&sums](const StageRecord& rec, const Body<double, 2>&) {
      sums.add(rec);
    };
    const OptimizeResult r = optimize(body, domain, o, solver, observer);
    state.PauseTiming();
    sums.set_counters(state, r);
    state.counters["particles"] = double(body.size());
    state.counters["mass_ratio"] = r.history.back().mass_ratio;
    state.counters["compliance"] = r.history.back().compliance;
    if (kinematics == Kinematics::small)
      state.counters["fe_compliance"] = element_compliance(element_problem(refinement), body);
    if (!r.converged) state.SkipWithError(r.stop_reason.c_str());
    state.ResumeTiming();
  }
}

void simp(benchmark::State& state) {
  // The reference's CHOLMOD calls under the same thread bounds as mpstopo's own solves.
  limit_blas_to_one_thread();
  const reference::SimpProblem<2> p = element_problem(int(state.range(0)));
  for (auto _ : state) {
    const reference::SimpResult r = reference::solve_simp(p);
    state.PauseTiming();
    const std::size_t half = std::size_t(p.nx) * std::size_t(p.ny) / 2;
    state.counters["iterations"] = r.iterations;
    state.counters["grey_compliance"] = r.compliance;
    state.counters["fe_compliance"] = reference::design_compliance(
        p, reference::attached_to_clamp(p, reference::round_to_volume(r.density, half)));
    state.ResumeTiming();
  }
}

// Minutes to an hour each, only with long_runs(): the 1280 x 800 design, SIMP above 160 x 100,
// the finite-kinematics design at 320 x 200.
const bool registered = [] {
  const auto each = [](benchmark::internal::Benchmark* b) {
    b->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
  };
  // {refinement, threads}
  auto* small = benchmark::RegisterBenchmark("design/small", design, Kinematics::small);
  small->ArgNames({"refinement", "threads"})
      ->Args({1, 1})
      ->Args({1, 2})
      ->Args({2, 1})
      ->Args({2, 2})
      ->Args({4, 2});
  if (long_runs()) small->Args({4, 1})->Args({8, 2});
  each(small);
  auto* finite = benchmark::RegisterBenchmark("design/finite", design, Kinematics::finite);
  finite->ArgNames({"refinement", "threads"})->Args({1, 2});
  if (long_runs()) finite->Args({2, 2});
  each(finite);
  auto* reference = benchmark::RegisterBenchmark("simp", simp);
  reference->ArgName("refinement")->Arg(1);
  if (long_runs()) reference->Arg(2)->Arg(4);
  each(reference);
  return true;
}();

}  // namespace
