// The [optimize] table of a scene, read only by the optimiser (see README, "Optimisation").
#pragma once

#include <vector>

#include "engine/box.h"
#include "engine/ca_eso_rule.h"
#include "engine/scene.h"

namespace mpstopo {

struct OptimizeSettings {
  RuleSettings rule;
  int max_stages = 200;
  double compliance_tolerance = 1e-3;
  std::vector<Box> frozen;
};

// Throws InputError naming the file, line and key, like the rest of the scene.
OptimizeSettings read_optimize_settings(const Scene& scene);

}  // namespace mpstopo
