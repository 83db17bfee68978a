// The pictures of a run: a body's design coloured by its von Mises stress on the scene's axes,
// with the design domain's removed material, the supports and the loads, undeformed or deformed
// (engine/io/picture.h). PNG, SVG or PDF by the file's extension.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/scene.h"
#include "engine/io/solid_view.h"
#include "engine/model/body.h"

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
SceneMarks scene_marks(const Scene& scene, const Body<Real, 2>& full);

// The design in its reference configuration.
template <class Real>
void write_topology_picture(const std::filesystem::path& file, const Body<Real, 2>& body, const Scene& scene,
                            const SceneMarks& marks, const std::string& what);

// The design deformed: each square moved by its displacement and turned by its rotation, both
// times `magnification`; 0 picks one so that the largest displacement is 5 % of the domain's
// larger side (1 when it already is more: true scale). The title states the magnification.
// Returns the magnification used.
template <class Real>
double write_deformed_picture(const std::filesystem::path& file, const Body<Real, 2>& body,
                              const Scene& scene, const SceneMarks& marks, const std::string& what,
                              double magnification = 0);

// The cubic lattice's rendered view (engine/io/solid_view.h): the body's cells seen obliquely,
// their faces on its surface shaded and coloured by von Mises, the supports dark, the loads as
// arrows. Deformed: each cell moved by its displacement and turned by its rotation, both times
// `magnification` (0 picks one as the 2D picture does); else the reference configuration.
// Returns the magnification used (0 for the reference).
template <class Real>
double write_solid_picture(const std::filesystem::path& file, const Body<Real, 3>& body, const Scene& scene,
                           const std::string& what, double magnification = 0, bool deformed = true);
// The cells that view draws: each surface cell's corners where the surface cells around a lattice
// vertex move it (each rigidly, by its displacement and rotation times `magnification`), on
// average, so that cells turned against each other leave no seam; 0 is the reference.
template <class Real>
std::vector<SolidCell> solid_cells(const Body<Real, 3>& body, double magnification);

// The section of the cubic lattice's body at its middle layer normal to axis `normal` (0, 1, 2 for
// x, y, z), seen along that axis with the other two on the page ((z, y), (x, z) or (x, y)): each
// particle of the layer a square moved by its in-plane displacement and turned by its rotation
// about the normal, times `magnification` (0 picks one). Returns the magnification used.
template <class Real>
double write_section_picture(const std::filesystem::path& file, const Body<Real, 3>& body, const Scene& scene,
                             int normal, const std::string& what, double magnification = 0);

}  // namespace mpstopo
