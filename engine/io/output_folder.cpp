#include "engine/io/output_folder.h"

#include <array>
#include <cctype>
#include <string>
#include <string_view>
#include <system_error>

#include "engine/io/output_file.h"
#include "engine/io/results_io.h"

namespace mpstopo {
namespace {

// prefix + four or more digits + suffix: a stage's file.
bool stage_file(std::string_view name, std::string_view prefix, std::string_view suffix) {
  if (name.size() < prefix.size() + suffix.size() + 4 || name.substr(0, prefix.size()) != prefix ||
      name.substr(name.size() - suffix.size()) != suffix)
    return false;
  for (const char c : name.substr(prefix.size(), name.size() - prefix.size() - suffix.size()))
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

bool written_by_a_run(const std::string& name) {
  static const std::array<std::string_view, 25> fixed = {
      "summary.json", "history.csv",      "final_particles.csv", "topology.png",  "relative_std.png",
      "stages.pvd",   "checkpoint.bin",   "particles.csv",       "state.vtu",     "von_mises.png",
      "probes.csv",   "final.vtu",        "topology_final.png",  "design.svg",    "design.dxf",
      "design.stl",   "deformed.png",     "deformed.svg",        "deformed.pdf",  "topology.svg",
      "topology.pdf", "relative_std.svg", "relative_std.pdf",    "evolution.png", "von_mises.svg"};
  for (const std::string_view f : fixed)
    if (name == f) return true;
  // A temporary file of a write that did not finish (engine/io/output_file.h).
  if (name.size() > 1 && name[0] == '.' && name.find(".writing-") != std::string::npos) return true;
  if (name == "design_smooth.stl") return true;
  // A run across MPI ranks: the parallel file of the state and its pieces, one a rank.
  if (name == "state.pvtu" || stage_file(name, "state_", ".vtu")) return true;
  // The sections of a 3D run's body (section_x.png, and the SVG and PDF of an optimisation's).
  for (const char* axis : {"x", "y", "z"})
    for (const char* ext : {".png", ".svg", ".pdf"})
      if (name == std::string("section_") + axis + ext) return true;
  return stage_file(name, "stage_", ".vtu") || stage_file(name, "topology_stage_", ".png");
}

}  // namespace

void prepare_output_folder(const std::filesystem::path& dir, bool resume) {
  ensure_directory(dir);
  if (resume) return;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || !written_by_a_run(name)) continue;
    std::filesystem::remove(entry.path(), ec);
    if (ec)
      throw EnvironmentError(entry.path().string() + ": cannot remove the previous run's file (" +
                             ec.message() + ")");
  }
  if (ec) throw EnvironmentError(dir.string() + ": cannot list the output folder (" + ec.message() + ")");
}

}  // namespace mpstopo
