// What an optimisation is asked to do: the rule's settings, the stage limit, the convergence
// test and the boxes that are never removed (a scene's [optimize] table, README "Optimisation").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/model/box.h"
#include "engine/model/region.h"
#include "engine/model/settings_schema.h"
#include "engine/optimize/ca_eso_rule.h"

namespace mpstopo {

// One load of a load case: the force on the particle of a cell, N.
struct CellLoad {
  std::int32_t i = 0, j = 0;
  double x = 0, y = 0;
  std::int32_t k = 0;  // on the cubic lattice: the cell's third index and the load's z component
  double z = 0;
};

// Loads that act together. The cases of an optimisation act one at a time: each is solved at every
// stage, and the rule ranks each particle's von Mises stresses of the cases combined as
// sqrt(sum_k (C_k / C_max) sigma_k^2), C_k the compliance of case k (engine/optimize/optimizer.cpp).
struct LoadCase {
  std::string name;
  std::vector<CellLoad> loads;
};

// x: the design is the same on both sides of the domain's vertical mid-line (x mirrored about
// it); y: about the horizontal mid-line; xy: both (engine/optimize/design_symmetry.h). On the cubic
// lattice these are the mid-planes normal to x and y, and z, xz, yz and xyz add the one normal to
// z. The bits of the value name the mirrored axes (x 1, y 2, z 4).
enum class Symmetry { none = 0, x = 1, y = 2, xy = 3, z = 4, xz = 5, yz = 6, xyz = 7 };

// Which design a run ends on: the best it met at the target mass (by compliance x mass ratio),
// stopping once none better has come for a while; or the last, as the stages left it.
enum class FinalDesign { best, last };

struct OptimizeSettings {
  RuleSettings rule;
  FinalDesign final_design = FinalDesign::best;
  int max_stages = 200;
  double compliance_tolerance = 1e-3;
  // final_design = "best": at the target mass, the run stops when its best design has not been
  // bettered for this many stages (the window of BESO's convergence test): the rule then only
  // trades material between designs no better than the best, and a design left to drift there
  // can end far worse (README, "Optimisation": the slender cantilever).
  int stall_stages = 10;
  // The static solves of the stages stop at this residual, relative to the load (or at the
  // scene's tolerance if that is looser); the final design is solved again to the scene's. The
  // rule ranks stresses, which need less accuracy than a deflection: measured on the 160 x 100
  // and 320 x 200 cantilevers, 1e-5 gives the same designs as 1e-6, cell for cell, and 1e-4
  // changes 0.5 % of the cells of the 320 x 200 one (README, "Stages that cost little").
  double stage_tolerance = 1e-5;
  Region frozen;  // never removed: boxes, circles, polygons, and the red cells of a domain picture
  std::vector<Box<3>> frozen_boxes;  // on the cubic lattice: boxes never removed
  // Two or more: the design is optimised for them all, each acting alone; none or one: for the
  // body's own loads. Every loaded particle of every case must be flagged `loaded` in the body.
  std::vector<LoadCase> load_cases;
  Symmetry symmetry = Symmetry::none;
};

// The keys of a scene's [optimize] table that are these settings, the rule's among them
// (engine/model/settings_schema.h); the frozen shapes and the load cases are read by the scene
// reader (engine/io/scene_toml.cpp). validate throws InputError naming the key whose value is out
// of range; the Optimizer calls the second first.
const SettingsSchema<RuleSettings>& rule_settings_schema();
const SettingsSchema<OptimizeSettings>& optimize_settings_schema();
void validate(const RuleSettings& rule);
void validate(const OptimizeSettings& settings);

std::string word_of(Symmetry symmetry);

}  // namespace mpstopo
