// mpstopo: topology optimisation with a particle (MPS) method. The public face of the engine.
//
//   #include <mpstopo/mpstopo.h>        // link mpstopo::engine (CMake: find_package(mpstopo))
//
// The engine is a library of a few plain types and functions, templated on the precision Real
// (float or double) of the particle columns. docs/MODEL.md gives the equations; the numbers in
// parentheses below are its equation numbers. Everything here is declared, and documented in
// full, in the header named after each call.
//
// 1. A body from code (engine/model/body.h, engine/model/conditions.h)
//
//      mpstopo::Material steel{100e9, 0.3, 5000.0};     // E (Pa), nu, rho (kg/m^3); thickness 1 m,
//                                                       // plane strain unless .plane says stress
//      mpstopo::Body<double, 2> body(steel, 0.01, 2.0,  // spacing l0 (m), influence radius re / l0,
//                                    mpstopo::SurfaceCorrection::directional);
//      body.fill({{-0.02, 0.0, 1.0, 0.1}});             // every lattice cell whose centre is in a box
//      body.rebuild_bonds();                            // bonds, once, from the reference lattice
//      mpstopo::fix(body, {-0.02, 0.0, 0.0, 0.1});      // support: x, y and rotation held at zero
//      mpstopo::apply_force(body, {0.99, 0.0, 1.0, 0.1}, {0.0, -1e5});  // N in total, shared
//
//    fix() and apply_force() / apply_traction() return how many particles their box selected.
//    Particle p sits at (body.x0(p), body.y0(p)) in the reference configuration; its columns are
//    body.particles.ux, uy (displacement, m), theta (rotation, rad), fx, fy, torque (internal
//    force of the last evaluation), sigma_m (hydrostatic stress, (7)) and von_mises ((18)-(19)).
//
// 2. A static solve (engine/solve/static_solver.h)
//
//      mpstopo::StaticSettings s;                       // finite kinematics, Newton, 1e-6 of the load
//      s.kinematics = mpstopo::Kinematics::finite;      // or ::small (linearised)
//      const mpstopo::StaticResult r = mpstopo::solve_static(body, s);
//      if (!r.converged) std::cerr << r.failure;        // says why (a mechanism, no supports, ...)
//
//    The solve starts from the body's current state (a warm start) and leaves the equilibrium in
//    it, its forces evaluated. mpstopo::evaluate_von_mises(body, s.kinematics) fills von_mises
//    (engine/model/force_evaluator.h).
//
// 3. A dynamic run (engine/solve/dynamic_solver.h)
//
//      mpstopo::DynamicSettings d;                      // end_time, output_interval (s), damping
//      d.end_time = 0.01;
//      d.output_interval = 1e-4;
//      const std::vector<mpstopo::ProbeSelection> probes{{"tip", mpstopo::particles_in(body, box)}};
//      const mpstopo::DynamicResult r = mpstopo::solve_dynamic(body, d, probes);
//
//    Symplectic Euler at a time step derived from the body's own highest frequency
//    (engine/solve/frequencies.h); r.history holds each probe's mean displacement over time
//    (mpstopo::probe_displacement, engine/model/probe.h).
//
// 4. An optimisation, stage by stage (engine/optimize/optimizer.h)
//
//      mpstopo::OptimizeSettings o;                     // rule (17)-(22), stage limit, frozen boxes
//      o.rule.target_mass_ratio = 0.5;
//      const mpstopo::DesignDomain domain(body, o.frozen);  // the full body: roles of its cells
//      mpstopo::Optimizer<double> run(body, domain, o, s, observer);
//      while (!run.finished()) run.apply(run.plan());   // or mpstopo::optimize(body, domain, o, s)
//
//    plan() reads the solved design (statistics, CA radius, the rule's removals and births, the
//    stopping test) and apply() moves to the next design, solved. The observer, a
//    std::function<void(const StageRecord&, const Body<Real, 2>&)>, sees each stage's record and
//    design; run.result() holds the history and the stop reason, and the body the final design.
//
// 5. The kernels alone (header-only, mpstopo::kernels): kernels/force_kernels_scalar.h and
//    kernels/force_kernels_simd.h take plain views of the caller's own arrays
//    (kernels/kernel_views.h). Through the engine they run the widest instruction set the
//    processor has (engine/model/simd_dispatch.h); included directly they are compiled for the
//    includer's flags.
//
// 6. Checks (engine/model/settings_schema.h, and the header of each settings struct):
//    mpstopo::validate(settings) throws mpstopo::InputError naming the key, the value and its
//    range, as the scene reader would; solve_static, solve_dynamic and the Optimizer call it first.
//    material_schema(), static_settings_schema(),
//    ... list every key with its default, range and unit.
//
// 7. Three dimensions (docs/MODEL.md section 6): a Body<Real, 3> on the cubic lattice with the
//    same calls and headers, boxes of six numbers and forces of three,
//
//      mpstopo::Body<double, 3> solid(steel, 0.0125, 2.0, mpstopo::SurfaceCorrection::directional);
//      solid.fill({-0.025, 0.0, 0.0, 1.0, 0.1, 0.1});  // [xmin, ymin, zmin, xmax, ymax, zmax]
//      solid.rebuild_bonds();
//      mpstopo::fix(solid, {-0.025, 0.0, 0.0, 0.0, 0.1, 0.1});          // all six unknowns
//      mpstopo::apply_force(solid, {0.9875, 0.0, 0.0, 1.0, 0.1, 0.1}, {0.0, -1e5, 0.0});
//      mpstopo::solve_static(solid, s);                 // also solve_dynamic, lowest_frequency
//
//    Its columns: ux, uy, uz, the rotation vector tx, ty, tz, its quaternion qw, qx, qy, qz,
//    fx, fy, fz, the torque mx, my, mz, sigma_m and von_mises (evaluate_von_mises).
//
// Only this header and <mpstopo/mpstopo_io.h> are the interface: the headers they include are
// there for them and may change between versions; the engine's other headers (the Newton step,
// the multilevel preconditioner, the sparse factorisations, ...) are neither installed nor in the
// include tree a parent project of add_subdirectory sees.
//
// Scene files (TOML), result files and pictures are in <mpstopo/mpstopo_io.h> (mpstopo::io).
// Results do not depend on the number of threads (TBB: tbb::global_control limits them).
#pragma once

#include <mpstopo/version.h>

#include "engine/model/body.h"
#include "engine/model/conditions.h"
#include "engine/model/energy.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/material.h"
#include "engine/model/probe.h"
#include "engine/model/simd_dispatch.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimize_settings.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/static_solver.h"
