// Force evaluation + integration on the cubic lattice, per kernel, kinematics and precision: the 3D
// counterpart of bench_kernels.cpp (46^3 = 97 336 particles against its 316^2). items_per_second
// counts particle-steps; bond_evaluations directed bonds per second, each of the two passes
// counted, the measure that compares the two lattices' kernels.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/time_integration.h"

using namespace mpstopo;

namespace {

template <class Real>
Body<Real, 3> cube_body(std::size_t particles) {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  const int side = int(std::lround(std::cbrt(double(particles))));
  const double l0 = 0.01;
  Body<Real, 3> body(m, l0, 2.0, SurfaceCorrection::directional);
  body.fill({0, 0, 0, side * l0, side * l0, side * l0});
  body.rebuild_bonds();
  // A smooth deformation with rotation, so the kernels do representative work.
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const double x = body.x0(q), y = body.y0(q), z = body.z0(q);
    p.ux[q] = Real(1e-4 * std::sin(3 * x + y - z));
    p.uy[q] = Real(1e-4 * std::cos(x - 2 * y + z));
    p.uz[q] = Real(1e-4 * std::sin(x + y + 2 * z));
    p.tx[q] = Real(1e-3 * std::sin(y * z));
    p.ty[q] = Real(1e-3 * std::sin(x * z));
    p.tz[q] = Real(1e-3 * std::sin(x * y));
  }
  evaluate_quaternions(p);
  return body;
}

template <class Real, Kinematics K, KernelPath P, int Threads>
void BM_step3(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, Threads);
  Body<Real, 3> body = cube_body<Real>(std::size_t(state.range(0)));
  for (auto _ : state) {
    evaluate_forces(body, K, P);
    integrate_step(body, {1e-8, 0.0, 1.0, P}, K);
    benchmark::DoNotOptimize(body.particles.ux.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(body.size()));
  state.counters["particles"] = double(body.size());
  state.counters["bond_evaluations"] = benchmark::Counter(
      double(state.iterations()) * 2 * double(body.bonds.count()) * 2, benchmark::Counter::kIsRate);
}

constexpr Kinematics kFinite = Kinematics::finite;
constexpr Kinematics kSmall = Kinematics::small;
constexpr KernelPath kScalar = KernelPath::scalar;
constexpr KernelPath kSimd = KernelPath::simd;

}  // namespace

BENCHMARK_TEMPLATE(BM_step3, double, kFinite, kScalar, 1)
    ->Name("step3d/scalar/finite/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step3, double, kFinite, kSimd, 1)
    ->Name("step3d/simd/finite/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step3, double, kSmall, kScalar, 1)
    ->Name("step3d/scalar/small/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step3, double, kSmall, kSimd, 1)
    ->Name("step3d/simd/small/double/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step3, float, kFinite, kSimd, 1)
    ->Name("step3d/simd/finite/float/threads:1")
    ->Arg(100000);
BENCHMARK_TEMPLATE(BM_step3, float, kSmall, kSimd, 1)->Name("step3d/simd/small/float/threads:1")->Arg(100000);
BENCHMARK_TEMPLATE(BM_step3, double, kFinite, kSimd, 2)
    ->Name("step3d/simd/finite/double/threads:2")
    ->Arg(100000);
