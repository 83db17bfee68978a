// Force evaluation + integration on either lattice, per kernel, kinematics and precision: a square
// of 316^2 particles (step/...) and a cube of 46^3 = 97 336 (step3d/...). items_per_second counts
// particle-steps; bond_evaluations directed bonds per second, each of the two passes counted, the
// measure that compares the two lattices' kernels (a particle has 8 bonds on the square lattice, 26
// on the cubic one). Single-threaded unless the name says otherwise.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/time_integration.h"

using namespace mpstopo;

namespace {

// A square or cube of about `particles` particles, in a smooth deformation with rotation, so that
// the kernels do representative work.
template <class Real, int Dimension>
Body<Real, Dimension> lattice_body(std::size_t particles) {
  Material m;
  m.young_modulus = 100e9;
  m.poisson_ratio = 0.3;
  m.density = 5000;
  const double l0 = 0.01;
  Body<Real, Dimension> body(m, l0, 2.0, SurfaceCorrection::directional);
  auto& p = body.particles;
  if constexpr (Dimension == 2) {
    const int side = int(std::lround(std::sqrt(double(particles))));
    body.fill({{0, 0, side * l0, side * l0}});
    body.rebuild_bonds();
    for (std::size_t q = 0; q < body.size(); ++q) {
      const double x = body.x0(q), y = body.y0(q);
      p.ux[q] = Real(1e-4 * std::sin(3 * x + y));
      p.uy[q] = Real(1e-4 * std::cos(x - 2 * y));
      p.theta[q] = Real(1e-3 * std::sin(x * y));
    }
  } else {
    const int side = int(std::lround(std::cbrt(double(particles))));
    body.fill({0, 0, 0, side * l0, side * l0, side * l0});
    body.rebuild_bonds();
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
  }
  return body;
}

template <class Real, int Dimension, Kinematics K, KernelPath P, int Threads>
void BM_step(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, Threads);
  Body<Real, Dimension> body = lattice_body<Real, Dimension>(std::size_t(state.range(0)));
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

// Each lattice's benchmarks, by name.
#define MPSTOPO_STEP(name, D, real, K, P, threads) \
  BENCHMARK_TEMPLATE(BM_step, real, D, K, P, threads)->Name(name)->Arg(100000)

MPSTOPO_STEP("step/scalar/finite/double/threads:1", 2, double, kFinite, kScalar, 1);
MPSTOPO_STEP("step/simd/finite/double/threads:1", 2, double, kFinite, kSimd, 1);
MPSTOPO_STEP("step/scalar/small/double/threads:1", 2, double, kSmall, kScalar, 1);
MPSTOPO_STEP("step/simd/small/double/threads:1", 2, double, kSmall, kSimd, 1);
MPSTOPO_STEP("step/scalar/finite/float/threads:1", 2, float, kFinite, kScalar, 1);
MPSTOPO_STEP("step/simd/finite/float/threads:1", 2, float, kFinite, kSimd, 1);
MPSTOPO_STEP("step/scalar/small/float/threads:1", 2, float, kSmall, kScalar, 1);
MPSTOPO_STEP("step/simd/small/float/threads:1", 2, float, kSmall, kSimd, 1);
MPSTOPO_STEP("step/simd/finite/double/threads:2", 2, double, kFinite, kSimd, 2);

MPSTOPO_STEP("step3d/scalar/finite/double/threads:1", 3, double, kFinite, kScalar, 1);
MPSTOPO_STEP("step3d/simd/finite/double/threads:1", 3, double, kFinite, kSimd, 1);
MPSTOPO_STEP("step3d/scalar/small/double/threads:1", 3, double, kSmall, kScalar, 1);
MPSTOPO_STEP("step3d/simd/small/double/threads:1", 3, double, kSmall, kSimd, 1);
MPSTOPO_STEP("step3d/simd/finite/float/threads:1", 3, float, kFinite, kSimd, 1);
MPSTOPO_STEP("step3d/simd/small/float/threads:1", 3, float, kSmall, kSimd, 1);
MPSTOPO_STEP("step3d/simd/finite/double/threads:2", 3, double, kFinite, kSimd, 2);
