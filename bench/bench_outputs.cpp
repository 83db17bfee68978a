// What the result files cost at scale: the .vtu writer, the outline and the geometry files on a
// 1000 x 1000 lattice (10^6 particles) holding a smooth, non-trivial state (a bending field), as
// a converged solve leaves it: a zero state would compress far better than a real one.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "engine/io/design_files.h"
#include "engine/io/vtk_files.h"
#include "engine/model/body.h"
#include "engine/model/cell_outline.h"

using namespace mpstopo;

namespace {

Body<double, 2>& big_body() {
  static Body<double, 2> body = [] {
    Material m;
    m.young_modulus = 1, m.poisson_ratio = 0.3, m.density = 1;
    Body<double, 2> b(m, 1.0, 2.0, SurfaceCorrection::directional);
    b.fill({{0, 0, 1000, 1000}});
    auto& p = b.particles;
    for (std::size_t q = 0; q < b.size(); ++q) {
      const double x = b.x0(q) / 1000, y = b.y0(q) / 1000 - 0.5;
      p.ux[q] = -y * x * (2 - x), p.uy[q] = x * x * (3 - x) / 3, p.theta[q] = x * (2 - x);
      p.von_mises[q] = std::abs(y) * (1 - x) + 1e-3 * std::sin(37 * x + 11 * y);
      p.sigma_m[q] = y * (1 - x);
      p.birth_stage[q] = std::int32_t(q % 7 == 0 ? 12 : 0);
    }
    return b;
  }();
  return body;
}

std::filesystem::path scratch(const char* name) { return std::filesystem::temp_directory_path() / name; }

void BM_write_vtu_1M(benchmark::State& state) {
  const Body<double, 2>& body = big_body();
  const auto file = scratch("mpstopo_bench.vtu");
  for (auto _ : state) write_vtu(file, body);
  const double bytes = double(std::filesystem::file_size(file));
  state.counters["MB"] = bytes / 1e6;
  state.counters["bytes_per_cell"] = bytes / double(body.size());
  std::filesystem::remove(file);
}
BENCHMARK(BM_write_vtu_1M)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_outline_1M(benchmark::State& state) {
  const Body<double, 2>& body = big_body();
  // A design with holes: every cell of a 1000 x 1000 lattice but a grid of 10 x 10 holes.
  std::vector<std::int32_t> i, j;
  for (std::size_t q = 0; q < body.size(); ++q)
    if (!(body.particles.i[q] % 20 < 10 && body.particles.j[q] % 20 < 10 && body.particles.i[q] > 0 &&
          body.particles.j[q] > 0))
      i.push_back(body.particles.i[q]), j.push_back(body.particles.j[q]);
  const bool smooth = state.range(0) != 0;
  std::size_t loops = 0;
  for (auto _ : state) loops = cell_outline(i.data(), j.data(), i.size(), smooth).loops.size();
  state.counters["loops"] = double(loops);
  state.counters["cells"] = double(i.size());
}
BENCHMARK(BM_outline_1M)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_design_file_1M(benchmark::State& state) {
  const Body<double, 2>& body = big_body();
  DesignCells cells;
  cells.i.assign(body.particles.i.begin(), body.particles.i.end());
  cells.j.assign(body.particles.j.begin(), body.particles.j.end());
  cells.spacing = 1, cells.thickness = 1;
  const auto format = GeometryFormat(state.range(0));
  const auto dir = std::filesystem::temp_directory_path();
  std::filesystem::path file;
  for (auto _ : state) file = write_design_files(dir, cells, {format}, false, "bench").front();
  state.counters["MB"] = double(std::filesystem::file_size(file)) / 1e6;
  std::filesystem::remove(file);
}
BENCHMARK(BM_design_file_1M)
    ->ArgName("svg0_dxf1_stl2")
    ->Arg(int(GeometryFormat::svg))
    ->Arg(int(GeometryFormat::dxf))
    ->Arg(int(GeometryFormat::stl))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace
