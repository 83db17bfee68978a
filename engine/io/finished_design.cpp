#include "engine/io/finished_design.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/io/scene.h"

namespace mpstopo {

FinishedDesign read_finished_design(const std::filesystem::path& dir) {
  const std::filesystem::path summary_file = dir / "summary.json", cells_file = dir / "final_particles.csv";
  std::ifstream summary_in(summary_file);
  if (!summary_in)
    throw InputError(summary_file.string() +
                     ": cannot open it: expected the folder of an `mpstopo optimize` run");
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(summary_in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(summary_file.string() + ": not JSON (" + e.what() + ")");
  }
  FinishedDesign design;
  const auto positive = [&](const char* key) {
    if (!summary.contains(key) || !summary[key].is_number() || !(summary[key].get<double>() > 0))
      throw InputError(
          summary_file.string() + ": " + key +
          ": expected a positive number (a summary of mpstopo 0.4 or later, from `mpstopo optimize`)");
    return summary[key].get<double>();
  };
  design.cells.spacing = positive("spacing");
  const bool solid = summary.contains("dimension") && summary["dimension"] == 3;
  if (!solid) design.cells.thickness = positive("thickness");
  if (summary.contains("name") && summary["name"].is_string())
    design.name = summary["name"].get<std::string>();

  std::ifstream in(cells_file);
  if (!in) throw InputError(cells_file.string() + ": cannot open it: expected the final design of the run");
  std::string line;
  const std::string header = solid ? "i,j,k," : "i,j,";
  if (!std::getline(in, line) || line.rfind(header, 0) != 0)
    throw InputError(cells_file.string() + ":1: expected the header " + header + "x0,y0,...");
  const auto index = [](long long v) { return v >= -(1LL << 30) && v <= (1LL << 30); };
  for (long row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    long long i = 0, j = 0, k = 0;
    char comma1 = 0, comma2 = 0, comma3 = ',';
    bool ok =
        bool(fields >> i >> comma1 >> j >> comma2) && comma1 == ',' && comma2 == ',' && index(i) && index(j);
    if (ok && solid) ok = bool(fields >> k >> comma3) && comma3 == ',' && index(k);
    if (!ok)
      throw InputError(cells_file.string() + ":" + std::to_string(row) +
                       ": expected a row starting with the cell indices " + (solid ? "i,j,k" : "i,j"));
    design.cells.i.push_back(std::int32_t(i));
    design.cells.j.push_back(std::int32_t(j));
    if (solid) design.cells.k.push_back(std::int32_t(k));
  }
  if (design.cells.i.empty()) throw InputError(cells_file.string() + ": no cells: the design is empty");
  return design;
}

}  // namespace mpstopo
