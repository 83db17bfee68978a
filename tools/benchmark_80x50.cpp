// The 80 x 50 cantilever benchmark: the compliance F.u of designs evaluated the same way, with
// bilinear plane-stress elements (E = 1, nu = 0.3, unit thickness), the left edge clamped and a
// unit load at the middle of the right edge:
//   - the SIMP reference (tools/reference/simp.h, filter radius 3), grey and rounded to 0/1;
//   - a particle design (final_particles.csv of `mpstopo optimize`), each particle one element.
// Each 0/1 design is evaluated twice: by the reference's own finite-element solve and by
// CalculiX (CPS4). Elements not joined to the clamp through shared edges are left out (they
// carry nothing, and CalculiX cannot solve a floating part).
//
//   benchmark_80x50 [--design final_particles.csv]... [--work DIR] [--json FILE]
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tools/cantilever_80x50_elements.h"

using namespace mpstopo;

namespace {

using cantilever_80x50::nx;
using cantilever_80x50::ny;

std::vector<bool> read_design(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  std::string line;
  std::getline(in, line);  // header: i,j,...
  std::vector<bool> solid(std::size_t(nx * ny), false);
  while (std::getline(in, line)) {
    int i = 0, j = 0;
    if (std::sscanf(line.c_str(), "%d,%d", &i, &j) == 2 && i >= 0 && i < nx && j >= 0 && j < ny)
      solid[std::size_t(j * nx + i)] = true;
  }
  return solid;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> designs;
  std::filesystem::path work =
      std::filesystem::temp_directory_path() / ("mpstopo_benchmark_80x50_" + std::to_string(::getpid()));
  std::string json_file;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--design" && k + 1 < argc)
      designs.push_back(argv[++k]);
    else if (a == "--work" && k + 1 < argc)
      work = argv[++k];
    else if (a == "--json" && k + 1 < argc)
      json_file = argv[++k];
    else {
      std::fprintf(stderr,
                   "usage: benchmark_80x50 [--design final_particles.csv]... [--work DIR] [--json FILE]\n");
      return 2;
    }
  }
  const reference::SimpProblem<2> p = cantilever_80x50::simp_problem();
  nlohmann::json out;
  const reference::SimpResult simp = reference::solve_simp(p);
  const std::vector<bool> rounded =
      reference::attached_to_clamp(p, reference::round_to_volume(simp.density, std::size_t(nx * ny / 2)));
  const auto report = [&](const std::string& label, const std::vector<bool>& solid) {
    const std::size_t count = std::size_t(std::count(solid.begin(), solid.end(), true));
    const double own = reference::design_compliance(p, solid);
    const double ccx =
        calculix::available() ? cantilever_80x50::calculix_compliance(solid, work, "design") : 0.0;
    std::printf("%-28s  volume %.4f  compliance: own FE %.3f, CalculiX %.3f\n", label.c_str(),
                double(count) / (nx * ny), own, ccx);
    out[label] = {{"volume_fraction", double(count) / (nx * ny)},
                  {"compliance_own_fe", own},
                  {"compliance_calculix", ccx}};
  };
  std::printf("SIMP, grey (%d iterations)    compliance %.3f\n", simp.iterations, simp.compliance);
  out["simp_grey"] = {{"compliance", simp.compliance}, {"iterations", simp.iterations}};
  report("simp_rounded", rounded);
  for (const std::string& d : designs) report(d, reference::attached_to_clamp(p, read_design(d)));
  if (!json_file.empty()) std::ofstream(json_file) << out.dump(2) << '\n';
  return 0;
}
