// libFuzzer target of the scene reader: any bytes given as a scene file either read as a scene
// or throw InputError. Anything else (another exception, a crash, undefined behaviour, a leak,
// a hang, a huge allocation) is a defect that libFuzzer and the sanitizers report. A scene that
// reads is also built into a body when its domain is small (2 000 cells at most: the bond table
// and surface correction of bodies up to 20 000 cells, under coverage tracing, held the fuzzer
// to 70 inputs a second, 36 minutes for its 150 000), so that the checks of supports, loads,
// probes and the frozen and void shapes against the particles run too; a 3D scene's body
// ([lattice] dimension = 3) likewise.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/model/lattice_extent.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mpstopo::Scene scene = mpstopo::parse_scene(text, "fuzz.toml");
    if (scene.lattice.dimension == 3) {
      // A 3D scene's body when its boxes hold 2 000 cells at most.
      double cells = 0;
      const double l0 = scene.lattice.spacing;
      for (const mpstopo::Box<3>& b : scene.domain_boxes)
        cells += ((b.xmax - b.xmin) / l0 + 1) * ((b.ymax - b.ymin) / l0 + 1) * ((b.zmax - b.zmin) / l0 + 1);
      if (cells <= 2000) {
        const auto body = mpstopo::build_body<double, 3>(scene);
        (void)mpstopo::select_probes(scene, body);
      }
      return 0;
    }
    const mpstopo::LatticeExtent extent =
        mpstopo::lattice_extent(scene.domain.bounds(scene.lattice.spacing), scene.lattice.spacing);
    if (extent.indices_fit && extent.cells <= 2000 && extent.bounding_cells <= 20000) {
      const auto body = mpstopo::build_body<double>(scene);
      (void)mpstopo::select_probes(scene, body);
      (void)mpstopo::scene_warnings(scene, body);
      (void)mpstopo::load_cases(scene, body);
    }
  } catch (const mpstopo::InputError&) {
    // The one way a bad scene may end.
  }
  return 0;
}
