// The keys of an optimisation's settings (engine/model/settings_schema.h): the scalar keys of a
// scene's [optimize] table, the rule's among them. The frozen shapes and the load cases are read
// by the scene reader (engine/io/scene_toml.cpp).
#pragma once

#include <string>

#include "engine/model/settings_schema.h"
#include "engine/optimize/optimize_settings.h"

namespace mpstopo {

const SettingsSchema<RuleSettings>& rule_settings_schema();
const SettingsSchema<OptimizeSettings>& optimize_settings_schema();

// Throw InputError naming the key whose value is out of range. The Optimizer calls the second
// first.
void validate(const RuleSettings& rule);
void validate(const OptimizeSettings& settings);

std::string word_of(Symmetry symmetry);

}  // namespace mpstopo
