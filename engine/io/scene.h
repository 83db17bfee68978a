// A scene: what to simulate, as read from a TOML file (see README, "The scene file").
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/box.h"
#include "engine/model/conditions.h"
#include "engine/model/errors.h"
#include "engine/model/material.h"
#include "engine/model/region.h"
#include "engine/optimize/optimize_settings.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {

enum class Analysis { static_equilibrium, dynamic };
enum class Precision { double_precision, single_precision };
// What the scene's numbers are in: SI (m, N, Pa, kg/m^3, s), or none (a dimensionless scene
// such as the paper's E = 1 benchmark: pictures and summaries print no units).
enum class Units { si, none };

struct LatticeSettings {
  double spacing = 0;           // l0, m
  double influence_radius = 2;  // re / l0
  SurfaceCorrection surface_correction = SurfaceCorrection::directional;
  int dimension = 2;  // 2: the square lattice; 3: the cubic lattice
};

enum class LoadKind { force, traction };

// The scene's conditions on its lattice, Dimension 2 or 3: boxes of 4 or 6 numbers [xmin, ymin(,
// zmin), xmax, ymax(, zmax)], forces of 2 or 3.
template <int Dimension>
struct Support {
  Box<Dimension> box;
  // Bit d holds unknown d (engine/model/conditions.h): x, y(, z), then the rotation(s).
  unsigned fix = all_unknowns<Dimension>;
};

template <int Dimension>
struct Load {
  using Kind = LoadKind;
  Box<Dimension> box;
  Kind kind = Kind::force;
  // force: N in total, shared equally; traction: Pa on each selected particle's face (of l0 on
  // the square lattice, whose forces are a unit thickness's; of l0^2 on the cubic one).
  Vector<Dimension> value{};
  std::string load_case;  // the load case it belongs to ([[load]] case); empty: the only one
};

template <int Dimension>
struct Probe {
  std::string name;
  Box<Dimension> box;
};

template <int Dimension>
struct SceneConditions {
  std::vector<Support<Dimension>> supports;
  std::vector<Load<Dimension>> loads;
  std::vector<Probe<Dimension>> probes;
};

// The [solver] table: the analysis, the precision and each solver's own settings, which a run
// hands to the solver as they are (engine/io/scene_keys.h declares the table's keys). The
// kinematics and the time step factor are keys of both solvers: the reader sets both.
struct SolverSettings {
  Analysis analysis = Analysis::static_equilibrium;
  Precision precision = Precision::double_precision;
  StaticSettings statics;
  DynamicSettings dynamics;
  Kinematics kinematics() const { return statics.kinematics; }
  void set_kinematics(Kinematics k) { statics.kinematics = dynamics.kinematics = k; }
};

// A file a scene reads besides its own text (the domain's picture), and the checksum of its
// bytes when it was read: a checkpoint holds them, so that a changed one refuses --resume.
struct InputFile {
  std::string path;
  std::uint64_t checksum = 0;
};

struct Scene {
  std::string name;
  Units units = Units::si;
  std::string source;             // the file it came from, for messages
  std::uint64_t fingerprint = 0;  // of the file's text: a checkpoint belongs to one scene
  std::vector<InputFile> inputs;  // the other files it read
  Material material;
  LatticeSettings lattice;
  // [domain] on the square lattice: boxes, circles, polygons and a picture's cells, less the void
  // shapes; on the cubic lattice the union of boxes less the void ones.
  Region domain;
  std::vector<CellIndex> domain_frozen_cells;  // the picture's red cells, [optimize] frozen too
  std::vector<Box<3>> domain_boxes, void_boxes;
  // The supports, loads and probes, on the scene's lattice: conditions<2>() or conditions<3>() as
  // lattice.dimension says (the other throws std::bad_variant_access).
  std::variant<SceneConditions<2>, SceneConditions<3>> lattice_conditions;
  template <int Dimension>
  SceneConditions<Dimension>& conditions() {
    return std::get<SceneConditions<Dimension>>(lattice_conditions);
  }
  template <int Dimension>
  const SceneConditions<Dimension>& conditions() const {
    return std::get<SceneConditions<Dimension>>(lattice_conditions);
  }
  SolverSettings solver;
  std::optional<OptimizeSettings> optimize;  // the [optimize] table, when the scene has one
  // What the reader accepted that most likely is not what was meant (a key the analysis does
  // not read, say), each a sentence naming the file and key.
  std::vector<std::string> warnings;
};

// Whether the scene's loads name load cases ([[load]] case: on every load or on none).
inline bool has_load_cases(const Scene& scene) {
  return std::visit([](const auto& c) { return !c.loads.empty() && !c.loads.front().load_case.empty(); },
                    scene.lattice_conditions);
}

// A scene file above this size is refused before it is read further.
inline constexpr std::size_t max_scene_bytes = std::size_t(16) << 20;

// The unit of a quantity in the scene's units: "m", "N", "Pa", ... for SI, "" for none.
std::string unit_of(const Scene& scene, const char* si_unit);

// Reads and checks a scene. Throws InputError naming the file, key and problem.
Scene load_scene(const std::string& path);
// The same from text already in memory; `source` names it in messages.
Scene parse_scene(const std::string& text, const std::string& source);

// The checksum of a scene's text (Scene::fingerprint, engine/io/checksum.h).
std::uint64_t text_fingerprint(const std::string& text);

// The scene's [optimize] settings. Throws InputError naming the file when it has none.
const OptimizeSettings& optimize_settings_of(const Scene& scene);

}  // namespace mpstopo
