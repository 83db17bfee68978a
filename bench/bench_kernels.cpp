// Force evaluation + integration on a square lattice, per kernel, kinematics and precision.
// items_per_second counts particle-steps. Single-threaded unless the name says otherwise.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/time_integration.h"

using namespace mpstopo;

namespace {

template <class Real>
Body<Real, 2> square_body(std::size_t particles) {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  const int side = int(std::lround(std::sqrt(double(particles))));
  const double l0 = 0.01;
  Body<Real, 2> body(m, l0, 2.0, SurfaceCorrection::directional);
  body.fill({{0, 0, side * l0, side * l0}});
  body.rebuild_bonds();
  // A smooth deformation with rotation, so the kernels do representative work.
  for (std::size_t p = 0; p < body.size(); ++p) {
    const double x = body.x0(p), y = body.y0(p);
    body.particles.ux[p] = Real(1e-4 * std::sin(3 * x + y));
    body.particles.uy[p] = Real(1e-4 * std::cos(x - 2 * y));
    body.particles.theta[p] = Real(1e-3 * std::sin(x * y));
  }
  return body;
}

template <class Real>
void step(Body<Real, 2>& body, Kinematics kin, KernelPath path, double dt) {
  evaluate_forces(body, kin, path);
  integrate_step(body, {dt, 0.0, 1.0, path}, kin);
}

template <class Real, Kinematics K, KernelPath P, int Threads>
void BM_step(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, Threads);
  Body<Real, 2> body = square_body<Real>(std::size_t(state.range(0)));
  for (auto _ : state) {
    step(body, K, P, 1e-8);
    benchmark::DoNotOptimize(body.particles.ux.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(body.size()));
  state.counters["particles"] = double(body.size());
  // Directed bonds evaluated per second, each pass counted: to compare with the cubic lattice's
  // kernels (bench_kernels_3d.cpp), whose particles have 26 bonds instead of 8.
  state.counters["bond_evaluations"] = benchmark::Counter(
      double(state.iterations()) * 2 * double(body.bonds.count()) * 2, benchmark::Counter::kIsRate);
}

constexpr Kinematics kFinite = Kinematics::finite;
constexpr Kinematics kSmall = Kinematics::small;
constexpr KernelPath kScalar = KernelPath::scalar;
constexpr KernelPath kSimd = KernelPath::simd;

}  // namespace

BENCHMARK_TEMPLATE(BM_step, double, kFinite, kScalar, 1)
    ->Name("step/scalar/finite/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, double, kFinite, kSimd, 1)
    ->Name("step/simd/finite/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, double, kSmall, kScalar, 1)
    ->Name("step/scalar/small/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, double, kSmall, kSimd, 1)->Name("step/simd/small/double/threads:1")->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, float, kFinite, kScalar, 1)
    ->Name("step/scalar/finite/float/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, float, kFinite, kSimd, 1)->Name("step/simd/finite/float/threads:1")->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, float, kSmall, kScalar, 1)
    ->Name("step/scalar/small/float/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, float, kSmall, kSimd, 1)->Name("step/simd/small/float/threads:1")->Arg(100000);
BENCHMARK_TEMPLATE(BM_step, double, kFinite, kSimd, 2)
    ->Name("step/simd/finite/double/threads:2")
    ->Arg(100000);
