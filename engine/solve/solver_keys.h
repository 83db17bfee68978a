// The keys of the static and the dynamic solver's settings (engine/model/settings_schema.h): the
// [solver] table of a scene is these two, with the analysis and the precision
// (engine/io/scene_keys.h).
#pragma once

#include <string>

#include "engine/model/settings_schema.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

const SettingsSchema<StaticSettings>& static_settings_schema();
const SettingsSchema<DynamicSettings>& dynamic_settings_schema();

// Throw InputError naming the key whose value is out of range; the dynamic one also when
// output_interval is not in (0, end_time]. solve_static and solve_dynamic call them first.
void validate(const StaticSettings& settings);
void validate(const DynamicSettings& settings);

// The words a scene writes for them ("finite", "newton", "auto").
std::string word_of(Kinematics kinematics);
std::string word_of(StaticMethod method);
std::string word_of(LinearSolver solver);

}  // namespace mpstopo
