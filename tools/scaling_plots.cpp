// The README's scaling plots, from Google Benchmark JSON files (--benchmark_out of mpstopo_bench):
//
//   scaling_plots --now NOW.json [--before BEFORE.json] -o DIR
//
// NOW.json (and BEFORE.json, the same benchmarks of an older build) hold the runs of
// `solve_from_rest/scaling / ...` (bench/bench_scaling.cpp), `design/...` and `simp/...`
// (bench/bench_designs.cpp). Writes DIR/scaling_solve.png (static solve: time per particle and
// Krylov iterations against the particle count: scaling_iterations.png), DIR/scaling_designs.png
// (whole designs: time against the cell count, mpstopo and SIMP) and DIR/scaling_compliance.png
// (their compliance, evaluated the same way).
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/plot.h"

using namespace mpstopo;

namespace {

struct Run {
  std::string name;
  nlohmann::json fields;
};

std::vector<Run> read_runs(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<Run> runs;
  for (const auto& b : j.at("benchmarks")) {
    if (b.value("run_type", "iteration") != "iteration" || b.contains("error_occurred")) continue;
    runs.push_back({b.at("run_name").get<std::string>(), b});
  }
  return runs;
}

// One series: the runs whose name starts with `prefix` and contains `part`, x and y read by the
// callables.
template <class X, class Y>
PlotSeries series(const std::vector<Run>& runs, const std::string& prefix, std::string label,
                  std::size_t colour, X x, Y y, const std::string& part = "") {
  PlotSeries s;
  s.label = std::move(label);
  s.colour = series_colour(colour);
  std::map<double, double> points;
  for (const Run& r : runs)
    if (r.name.rfind(prefix, 0) == 0 && r.name.find(part) != std::string::npos)
      points[x(r.fields)] = y(r.fields);
  for (const auto& [px, py] : points) s.x.push_back(px), s.y.push_back(py);
  return s;
}

double seconds(const nlohmann::json& b) {
  const std::string unit = b.value("time_unit", "s");
  const double t = b.at("real_time").get<double>();
  return unit == "ms" ? t * 1e-3 : unit == "us" ? t * 1e-6 : unit == "ns" ? t * 1e-9 : t;
}

void keep_nonempty(std::vector<PlotSeries>& all) {
  std::erase_if(all, [](const PlotSeries& s) { return s.x.empty(); });
}

}  // namespace

int main(int argc, char** argv) {
  std::string now_file, before_file, dir;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--now" && k + 1 < argc)
      now_file = argv[++k];
    else if (a == "--before" && k + 1 < argc)
      before_file = argv[++k];
    else if (a == "-o" && k + 1 < argc)
      dir = argv[++k];
    else
      now_file.clear(), k = argc;
  }
  if (now_file.empty() || dir.empty()) {
    std::fprintf(stderr, "usage: scaling_plots --now NOW.json [--before BEFORE.json] -o DIR\n");
    return 2;
  }
  try {
    const std::vector<Run> now = read_runs(now_file);
    const std::vector<Run> before = before_file.empty() ? std::vector<Run>{} : read_runs(before_file);
    const auto particles = [](const nlohmann::json& b) { return b.at("particles").get<double>(); };
    const auto per_particle = [](const nlohmann::json& b) { return b.at("s_per_Mparticle").get<double>(); };
    const auto krylov = [](const nlohmann::json& b) { return b.at("krylov").get<double>(); };
    const std::string small = "solve_from_rest/scaling / small / auto",
                      finite = "solve_from_rest/scaling / finite / auto";
    std::vector<PlotSeries> time{
        series(now, small, "multilevel, small kinematics", 0, particles, per_particle),
        series(now, finite, "multilevel, finite kinematics", 1, particles, per_particle),
        series(before, small, "two-level (0.4.0), small kinematics", 2, particles, per_particle),
        series(now, "solve_from_rest/scaling / small / block_jacobi", "block Jacobi alone, small kinematics",
               3, particles, per_particle)};
    keep_nonempty(time);
    write_plot(std::filesystem::path(dir) / "scaling_solve.png", time,
               {"Static solve from rest to 1e-6 of the load, 2 cores", "particles",
                "seconds per million particles", true, true, 960, 600});
    std::vector<PlotSeries> iterations{
        series(now, small, "multilevel, small kinematics (CG)", 0, particles, krylov),
        series(now, finite, "multilevel, finite kinematics (GMRES, all Newton steps)", 1, particles, krylov),
        series(before, small, "two-level (0.4.0), small kinematics", 2, particles, krylov)};
    keep_nonempty(iterations);
    write_plot(
        std::filesystem::path(dir) / "scaling_iterations.png", iterations,
        {"Krylov iterations of the static solve", "particles", "Krylov iterations", true, false, 960, 600});

    // The design domain's cells: 160 x 100 times the refinement squared.
    const auto cells = [](const nlohmann::json& b) {
      const std::string name = b.at("run_name").get<std::string>();
      const double r = std::stod(name.substr(name.find("refinement:") + 11));
      return 16000.0 * r * r;
    };
    std::vector<PlotSeries> designs{
        series(now, "design/small/", "mpstopo, small kinematics", 0, cells, seconds, "threads:2"),
        series(before, "design/small/", "mpstopo 0.4.0, small kinematics", 2, cells, seconds, "threads:2"),
        series(now, "design/finite/", "mpstopo, finite kinematics", 1, cells, seconds, "threads:2"),
        series(before, "design/finite/", "mpstopo 0.4.0, finite kinematics", 3, cells, seconds, "threads:2"),
        series(now, "simp", "SIMP reference (tools/reference)", 4, cells, seconds)};
    keep_nonempty(designs);
    write_plot(std::filesystem::path(dir) / "scaling_designs.png", designs,
               {"Whole cantilever design to mass ratio 0.5, 2 cores", "design domain cells", "seconds", true,
                true, 960, 600});
    const auto fe = [](const nlohmann::json& b) { return b.at("fe_compliance").get<double>(); };
    std::vector<PlotSeries> compliance{series(now, "design/small/", "mpstopo", 0, cells, fe, "threads:2"),
                                       series(now, "simp", "SIMP rounded to 0/1", 4, cells, fe)};
    keep_nonempty(compliance);
    write_plot(std::filesystem::path(dir) / "scaling_compliance.png", compliance,
               {"Compliance F.u of the 0/1 designs, bilinear elements on the cells", "design domain cells",
                "compliance", true, false, 960, 600});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scaling_plots: %s\n", e.what());
    return 1;
  }
  return 0;
}
