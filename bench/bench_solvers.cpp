// Static solves per method and one optimisation stage on the 160 x 100 cantilever
// (scenes/cantilever_160x100.toml). One iteration each: these are seconds long, and the wall time
// is what counts. Counters: Newton/relaxation iterations, Krylov iterations, the residual reached,
// and the load-point displacement (the same equilibrium for every method).
#include <benchmark/benchmark.h>

#include <string>

#include "engine/io/scene_setup.h"
#include "engine/model/force_evaluator.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/static_solver.h"

using namespace mpstopo;

namespace {

Scene scene(const std::string& name, Kinematics kinematics) {
  Scene s = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/" + name);
  s.solver.set_kinematics(kinematics);
  // Finite kinematics on the benchmark: a load 100 times smaller keeps the deflection at a few per
  // mille of the span, where a design is meaningful (E = 1, unit load deflects it by half).
  if (kinematics == Kinematics::finite) s.conditions<2>().loads[0].value[1] *= 0.01;
  return s;
}

StaticSettings settings(const Scene& s, StaticMethod method, LinearSolver linear) {
  StaticSettings ss;
  ss.kinematics = s.solver.kinematics();
  ss.method = method;
  ss.linear_solver = linear;
  ss.tolerance = 1e-6;
  ss.max_iterations = method == StaticMethod::dynamic_relaxation ? 5'000'000 : 1000;
  return ss;
}

void report(benchmark::State& state, const Body<double, 2>& body, const Scene& s, const StaticResult& r) {
  state.counters["iterations"] = double(r.iterations);
  state.counters["krylov"] = double(r.krylov_iterations);
  state.counters["residual"] = r.residual;
  state.counters["converged"] = r.converged ? 1 : 0;
  state.counters["particles"] = double(body.size());
  const auto probes = select_probes(s, body);
  if (!probes.empty()) state.counters["load_uy"] = probe_displacement(body, probes[0])[1];
  if (!r.converged) state.SkipWithError(("not converged: " + r.failure).c_str());
}

// The design after one optimisation stage of the optimiser itself (its plan, applied and cleaned
// up), at the previous equilibrium (the warm start).
Body<double, 2> after_one_stage(const Scene& s) {
  Body<double, 2> body = build_body<double>(s);
  const OptimizeSettings& o = optimize_settings_of(s);
  const DesignDomain domain(body, o.frozen);
  Optimizer<double> run(body, domain, o, settings(s, StaticMethod::newton, LinearSolver::automatic));
  return run.next_design(run.plan(), 1.0);
}

void static_solve(benchmark::State& state, Kinematics kin, StaticMethod method, LinearSolver linear,
                  bool warm) {
  const Scene s = scene("cantilever_160x100.toml", kin);
  const Body<double, 2> start = warm ? after_one_stage(s) : build_body<double>(s);
  for (auto _ : state) {
    state.PauseTiming();
    Body<double, 2> body = start;
    state.ResumeTiming();
    const StaticResult r = solve_static(body, settings(s, method, linear));
    state.PauseTiming();
    report(state, body, s, r);
    state.ResumeTiming();
  }
}

// One whole stage from the full domain: the solve from rest, the rule's plan, and the next design
// compacted, cleaned up and solved from the previous equilibrium.
void one_stage(benchmark::State& state, Kinematics kin) {
  const Scene s = scene("cantilever_160x100.toml", kin);
  for (auto _ : state) {
    Body<double, 2> body = build_body<double>(s);
    const OptimizeSettings& o = optimize_settings_of(s);
    const DesignDomain domain(body, o.frozen);
    Optimizer<double> run(body, domain, o, settings(s, StaticMethod::newton, LinearSolver::automatic));
    run.apply(run.plan());
    state.counters["stages"] = double(run.result().history.size());
    state.counters["particles"] = double(body.size());
  }
}

constexpr auto kSmall = Kinematics::small;
constexpr auto kFinite = Kinematics::finite;
constexpr auto kNewton = StaticMethod::newton;
constexpr auto kRelaxation = StaticMethod::dynamic_relaxation;

}  // namespace

#define SOLVE(name, ...) \
  BENCHMARK_CAPTURE(static_solve, name, __VA_ARGS__)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime()

SOLVE(160x100 / small / from_rest / newton_auto, kSmall, kNewton, LinearSolver::automatic, false);
SOLVE(160x100 / small / from_rest / newton_direct, kSmall, kNewton, LinearSolver::direct, false);
SOLVE(160x100 / small / from_rest / newton_block_jacobi, kSmall, kNewton, LinearSolver::block_jacobi, false);
SOLVE(160x100 / small / from_rest / dynamic_relaxation, kSmall, kRelaxation, LinearSolver::automatic, false);
SOLVE(160x100 / small / warm_after_one_stage / newton_auto, kSmall, kNewton, LinearSolver::automatic, true);
SOLVE(160x100 / small / warm_after_one_stage / newton_direct, kSmall, kNewton, LinearSolver::direct, true);
SOLVE(160x100 / small / warm_after_one_stage / newton_block_jacobi, kSmall, kNewton, LinearSolver::block_jacobi,
      true);
SOLVE(160x100 / small / warm_after_one_stage / dynamic_relaxation, kSmall, kRelaxation,
      LinearSolver::automatic, true);
SOLVE(160x100 / finite / from_rest / newton_auto, kFinite, kNewton, LinearSolver::automatic, false);
SOLVE(160x100 / finite / from_rest / newton_direct, kFinite, kNewton, LinearSolver::direct, false);
SOLVE(160x100 / finite / from_rest / dynamic_relaxation, kFinite, kRelaxation, LinearSolver::automatic,
      false);
SOLVE(160x100 / finite / warm_after_one_stage / newton_auto, kFinite, kNewton, LinearSolver::automatic, true);
SOLVE(160x100 / finite / warm_after_one_stage / newton_direct, kFinite, kNewton, LinearSolver::direct, true);
SOLVE(160x100 / finite / warm_after_one_stage / dynamic_relaxation, kFinite, kRelaxation,
      LinearSolver::automatic, true);

BENCHMARK_CAPTURE(one_stage, 160x100 / small, kSmall)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(one_stage, 160x100 / finite, kFinite)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
