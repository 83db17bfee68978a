// mpstopo's file formats: scene files in, result files and pictures out.
//
//   #include <mpstopo/mpstopo_io.h>     // link mpstopo::io (which brings mpstopo::engine)
//
// 1. A scene file (engine/io/scene.h, engine/io/scene_setup.h; the format: README, "The scene
//    file")
//
//      const mpstopo::Scene scene = mpstopo::load_scene("scenes/cantilever.toml");
//      mpstopo::Body<double, 2> body = mpstopo::build_body<double>(scene);   // supports, loads applied
//      const auto probes = mpstopo::select_probes(scene, body);
//      const mpstopo::StaticSettings s = scene.solver.statics;
//      const mpstopo::OptimizeSettings& o = mpstopo::optimize_settings_of(scene);  // [optimize]
//
//    Each throws mpstopo::InputError with a message that names the file, the line, the key, the
//    value and what was expected.
//
// 2. Result files (engine/io/results_io.h, engine/io/vtk_files.h): write_particles_csv,
//    write_probes_csv, write_json, write_vtu and write_pvd (ParaView); the design as geometry
//    (engine/io/design_files.h): write_outline_svg, write_outline_dxf, write_design_stl, of
//    cell_outline (engine/model/cell_outline.h); pictures (engine/io/picture.h,
//    engine/io/plot.h, engine/io/body_pictures.h): write_picture (one square per particle,
//    coloured by a value), write_plot (line plots), write_topology_picture and
//    write_deformed_picture; of a 3D body write_solid_picture (a rendered view, the cells of
//    engine/io/solid_view.h) and write_section_picture; PNG, SVG or PDF by the file's extension. Each throws
//    std::runtime_error (EnvironmentError) naming the file when it cannot write.
//
// 3. The settings' keys of a scene's tables (engine/io/scene_keys.h): settings_tables() (what
//    `mpstopo keys` prints), settings_json(scene) (summary.json's "settings").
//
// 4. The runs of the mpstopo program (engine/io/simulation.h, engine/io/optimization_run.h):
//    simulate(scene, dir, log) and run_optimization(scene, dir, options, log) write every file
//    of `mpstopo simulate` and `mpstopo optimize` and return the summary as JSON.
#pragma once

#include <mpstopo/mpstopo.h>

#include "engine/io/body_pictures.h"
#include "engine/io/design_files.h"
#include "engine/io/optimization_run.h"
#include "engine/io/picture.h"
#include "engine/io/plot.h"
#include "engine/io/results_io.h"
#include "engine/io/scene.h"
#include "engine/io/scene_keys.h"
#include "engine/io/scene_setup.h"
#include "engine/io/simulation.h"
#include "engine/io/solid_view.h"
#include "engine/io/vtk_files.h"
