// The 3D cantilever of the SIMP comparison (tools/cantilever_3d_comparison.h) at a size of one's
// choice: both designs, CalculiX's compliances, the ratio and each method's time, as JSON.
//
//   cantilever_3d_study NX NY NZ [--volume V] [--filter CELLS] [--no-simp] [--rate ER]
//                       [--average paper|local] [--ca-radius RC0]
//
// --no-simp: mpstopo's design and its compliance only (SIMP at 48 x 24 x 24 takes 38 minutes here).
// --rate, --average and --ca-radius: mpstopo's evolution_rate, stress_average and initial_ca_radius
// (README "Optimisation"; the defaults otherwise).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "tools/calculix/calculix_model.h"
#include "tools/cantilever_3d_comparison.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: cantilever_3d_study NX NY NZ [--volume V] [--filter CELLS] [--no-simp] [--rate ER]\n"
                 "                           [--average paper|local] [--ca-radius RC0]\n");
    return 2;
  }
  try {
    const int nx = std::stoi(argv[1]), ny = std::stoi(argv[2]), nz = std::stoi(argv[3]);
    double volume = 0.3, filter = 1.5;
    bool with_simp = true;
    mpstopo::RuleSettings rule;
    for (int k = 4; k < argc; ++k) {
      const std::string a = argv[k];
      if (a == "--volume" && k + 1 < argc)
        volume = std::stod(argv[++k]);
      else if (a == "--filter" && k + 1 < argc)
        filter = std::stod(argv[++k]);
      else if (a == "--no-simp")
        with_simp = false;
      else if (a == "--rate" && k + 1 < argc)
        rule.evolution_rate = std::stod(argv[++k]);
      else if (a == "--ca-radius" && k + 1 < argc)
        rule.initial_ca_radius = std::stod(argv[++k]);
      else if (a == "--average" && k + 1 < argc) {
        const std::string w = argv[++k];
        if (w != "paper" && w != "local")
          throw std::invalid_argument("--average takes paper or local, not " + w);
        rule.stress_average = w == "local" ? mpstopo::StressAverage::local : mpstopo::StressAverage::paper;
      } else
        throw std::invalid_argument("unknown argument " + a);
    }
    if (nx < 2 || ny < 1 || nz < 1 || !(volume > 0 && volume < 1) || !(filter >= 0) ||
        !(rule.evolution_rate > 0 && rule.evolution_rate <= 1) || !(rule.initial_ca_radius >= 1))
      throw std::invalid_argument(
          "expected NX >= 2, NY, NZ >= 1, 0 < V < 1, CELLS >= 0, 0 < ER <= 1 and RC0 >= 1");
    if (!mpstopo::calculix::available())
      throw std::runtime_error("CalculiX (ccx) is needed: run tools/setup.sh");
    const auto c = mpstopo::study::compare_cantilever_3d(nx, ny, nz, volume, filter, with_simp, rule);
    nlohmann::json out;
    out["size"] = {nx, ny, nz};
    out["volume_fraction"] = volume;
    out["filter_cells"] = filter;
    out["evolution_rate"] = rule.evolution_rate;
    out["stress_average"] = rule.stress_average == mpstopo::StressAverage::local ? "local" : "paper";
    out["initial_ca_radius"] = rule.initial_ca_radius;
    out["mpstopo"] = {
        {"cells", c.cells}, {"compliance", c.compliance}, {"stages", c.stages}, {"seconds", c.seconds}};
    if (with_simp) {
      out["simp"] = {{"cells", c.simp_cells},
                     {"compliance", c.simp_compliance},
                     {"iterations", c.simp_iterations},
                     {"seconds", c.simp_seconds}};
      out["ratio"] = c.ratio;
    }
    out["calculix_seconds"] = c.calculix_seconds;
    std::cout << out.dump(2) << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cantilever_3d_study: %s\n", e.what());
    return 2;
  }
}
