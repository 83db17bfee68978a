// The pictures of a run: a body's design coloured by its von Mises stress on the scene's axes,
// with the design domain's removed material, the supports and the loads, undeformed or deformed
// (engine/io/picture.h). PNG, SVG or PDF by the file's extension.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/scene.h"
#include "engine/model/body.h"
#include "engine/model/body_3d.h"

namespace mpstopo {

// What the pictures of one scene share: the domain's cells, the supports, the load arrows.
struct SceneMarks {
  std::vector<std::array<double, 2>> domain;  // centres of every cell of the full domain
  std::vector<std::array<double, 2>> supports;
  struct Arrow {
    double x, y, fx, fy;
  };
  std::vector<Arrow> loads;  // one a [[load]], at its particles' centre
};
template <class Real>
SceneMarks scene_marks(const Scene& scene, const Body<Real>& full);

// The design in its reference configuration.
template <class Real>
void write_topology_picture(const std::filesystem::path& file, const Body<Real>& body, const Scene& scene,
                            const SceneMarks& marks, const std::string& what);

// The design deformed: each square moved by its displacement and turned by its rotation, both
// times `magnification`; 0 picks one so that the largest displacement is 5 % of the domain's
// larger side (1 when it already is more: true scale). The title states the magnification.
// Returns the magnification used.
template <class Real>
double write_deformed_picture(const std::filesystem::path& file, const Body<Real>& body, const Scene& scene,
                              const SceneMarks& marks, const std::string& what, double magnification = 0);

// The cubic lattice's marks and deformed picture, for now the body's middle layer in z seen along
// z (the section's particles moved by their x and y displacement, turned by their rotation about z).
template <class Real>
SceneMarks scene_marks(const Scene& scene, const Body3<Real>& full);
template <class Real>
double write_deformed_picture(const std::filesystem::path& file, const Body3<Real>& body, const Scene& scene,
                              const SceneMarks& marks, const std::string& what, double magnification = 0);

}  // namespace mpstopo
