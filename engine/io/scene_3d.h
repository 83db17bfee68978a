// The parts of a scene on the cubic lattice ([lattice] dimension = 3): the domain, supports, loads
// and probes with boxes of six numbers [xmin, ymin, zmin, xmax, ymax, zmax] and forces of three
// [fx, fy, fz], the 2D forms with z added in place (README, "Three dimensions").
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/model/box.h"

namespace mpstopo {

struct Support3 {
  Box<3> box;
  unsigned fix = 0x3f;  // bit d holds unknown d: 0-2 x, y, z; 3-5 the rotation about x, y, z
};

struct Load3 {
  Box<3> box;
  enum class Kind { force, traction } kind = Kind::force;
  // force: N in total, shared equally; traction: Pa on each selected particle's face of l0^2.
  std::array<double, 3> value{0, 0, 0};
  std::string load_case;  // the load case it belongs to ([[load]] case); empty: the only one
};

struct Probe3 {
  std::string name;
  Box<3> box;
};

struct SolidScene {
  std::vector<Box<3>> boxes, void_boxes;  // [domain]: the union of boxes less the void ones
  std::vector<Support3> supports;
  std::vector<Load3> loads;
  std::vector<Probe3> probes;
};

}  // namespace mpstopo
