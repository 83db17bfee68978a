// The benchmark body of the scaling benchmarks: the cantilever of scenes/cantilever_160x100.toml
// with its spacing divided by `refinement` (160 x 100 cells at 1, 1280 x 800 at 8: the same body,
// supports and load). Finite kinematics with a load a hundredth of the scene's, as in
// bench_solvers.cpp: the deflection then stays at a few per mille of the span, where a design is
// meaningful (E = 1, and the unit load deflects the beam by half its depth).
#pragma once

#include <string>

#include "engine/io/scene.h"

inline mpstopo::Scene refined_cantilever(int refinement, mpstopo::Kinematics kinematics) {
  mpstopo::Scene s = mpstopo::load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/cantilever_160x100.toml");
  s.lattice.spacing /= refinement;
  s.solver.set_kinematics(kinematics);
  if (kinematics == mpstopo::Kinematics::finite) s.conditions<2>().loads[0].value[1] *= 0.01;
  return s;
}
