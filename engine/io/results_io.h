// Files a run writes: particle tables (CSV), probe histories (CSV) and JSON summaries (the
// ParaView files: engine/io/vtk_files.h).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/scene_setup.h"
#include "engine/model/body.h"
#include "engine/solve/dynamic_solver.h"

namespace mpstopo {

// The shortest text that reads back to the same double: the CSV and ParaView files keep every
// bit of a value without printing 17 digits of each. %.Ng with the fewest N from 9 to 17.
std::string shortest_text(double v);
// The same into `out` (at least 32 bytes, not terminated); returns its length.
std::size_t shortest_text(double v, char* out);

// Creates the directory if missing; throws std::runtime_error naming it when it cannot.
void ensure_directory(const std::filesystem::path& dir);

// i,j,x0,y0,ux,uy,rotation,von_mises,hydrostatic: one row per particle.
template <class Real>
void write_particles_csv(const std::filesystem::path& file, const Body<Real, 2>& body);
// The cubic lattice's: i, j, k, x0, y0, z0, ux, uy, uz, the rotation vector, von_mises, hydrostatic.
template <class Real>
void write_particles_csv(const std::filesystem::path& file, const Body<Real, 3>& body);

// time, then NAME_ux,NAME_uy for every probe.
void write_probes_csv(const std::filesystem::path& file, const std::vector<ProbeSelection>& probes,
                      const ProbeHistory& history);

void write_json(const std::filesystem::path& file, const nlohmann::json& value);

}  // namespace mpstopo
