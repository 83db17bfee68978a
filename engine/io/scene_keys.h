// The keys of a scene's settings tables, each declared once (engine/model/settings_schema.h):
// [material] (engine/model/material.h), [lattice], [solver] and the scalar keys of [optimize]
// (engine/optimize/optimize_keys.h). The reader, the summary's echo of the settings, the
// word of an enum in messages, `mpstopo keys` and the README's tables come from them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/io/scene.h"
#include "engine/model/settings_schema.h"

namespace mpstopo {

const SettingsSchema<LatticeSettings>& lattice_schema();
const SettingsSchema<SolverSettings>& solver_schema();

// The README's key tables, one after another: what `mpstopo keys` prints.
std::string settings_tables();
// One of them by its table's name ("material", "lattice", "solver", "optimize"); empty for
// another name.
std::string settings_table(const std::string& table);

// The scene's settings as it ran, every key of every table (summary.json "settings").
nlohmann::json settings_json(const Scene& scene);

std::string word_of(Analysis analysis);
std::string word_of(Precision precision);
std::string word_of(SurfaceCorrection correction);

}  // namespace mpstopo
