// What an optimisation is asked to do: the rule's settings, the stage limit, the convergence
// test and the boxes that are never removed (a scene's [optimize] table, README "Optimisation").
#pragma once

#include <vector>

#include "engine/model/region.h"
#include "engine/optimize/ca_eso_rule.h"

namespace mpstopo {

struct OptimizeSettings {
  RuleSettings rule;
  int max_stages = 200;
  double compliance_tolerance = 1e-3;
  Region frozen;  // never removed: boxes, circles, polygons, and the red cells of a domain picture
};

}  // namespace mpstopo
