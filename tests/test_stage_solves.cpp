// The cost of a design's solves (issue 20): with a coarse space that follows the material, a
// design with holes needs about as many conjugate-gradient iterations as the full domain.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/optimizer.h"
#include "engine/optimize/topology_change.h"
#include "engine/solve/lattice_aggregates.h"
#include "engine/solve/static_solver.h"

using namespace mpstopo;

namespace {

// The cantilever of scenes/cantilever_160x100.toml with its spacing divided by `refinement`.
Scene cantilever_160x100(int refinement) {
  Scene s = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/cantilever_160x100.toml");
  s.lattice.spacing /= refinement;
  return s;
}

// Conjugate-gradient iterations of a solve from rest, to the tolerance of the stages' solves.
long long iterations_from_rest(Body<double, 2> body, const Scene& s) {
  StaticSettings ss = s.solver.statics;
  ss.tolerance = std::max(ss.tolerance, optimize_settings_of(s).stage_tolerance);
  const StaticResult r = solve_static(body, ss);
  REQUIRE(r.converged);
  return r.krylov_iterations;
}

}  // namespace

TEST_CASE(
    "a design's solves take at most 1.5 times the iterations of the full domain at 160 x 100 to 640 x 400" *
    doctest::test_suite("slow")) {
  // The design of 160 x 100 cells, and the CG iterations of its stages' solves, each from the
  // previous stage's equilibrium.
  const Scene coarse = cantilever_160x100(1);
  Body<double, 2> design = build_body<double>(coarse);
  const Body<double, 2> full = design;
  const OptimizeSettings& o = optimize_settings_of(coarse);
  const DesignDomain domain(design, o.frozen);
  domain.mark_frozen(design);
  long long stage_iterations = 0, stages = 0;
  const StageObserver<double> observer = [&](const StageRecord& rec, const Body<double, 2>&) {
    stage_iterations += rec.krylov_iterations;
    ++stages;
  };
  const OptimizeResult r = optimize(design, domain, o, coarse.solver.statics, observer);
  REQUIRE(r.converged);
  const long long full_160 = iterations_from_rest(full, coarse);
  const double per_stage = double(stage_iterations) / double(stages);
  MESSAGE("160 x 100: " << per_stage << " CG iterations a stage, " << full_160
                        << " for the full domain from rest");
  CHECK(per_stage <= 1.5 * double(full_160));

  // The same design drawn on the finer lattices (each cell becomes refinement^2 cells; the clamp,
  // outside the design domain, stays whole), solved from rest: a harder start than a stage's
  // warm one, so a bound on it bounds the stages' solves at those sizes.
  for (const int refinement : {2, 4}) {
    CAPTURE(refinement);
    const Scene s = cantilever_160x100(refinement);
    Body<double, 2> body = build_body<double>(s);
    const Body<double, 2> fine_full = body;
    std::vector<bool> in_design(std::size_t(160 * 100), false);
    for (std::size_t q = 0; q < design.size(); ++q)
      if (design.particles.i[q] >= 0)
        in_design[std::size_t(design.particles.j[q] * 160 + design.particles.i[q])] = true;
    std::vector<bool> keep(body.size());
    for (std::size_t q = 0; q < body.size(); ++q) {
      const int i = floor_div(body.particles.i[q], refinement),
                j = floor_div(body.particles.j[q], refinement);
      keep[q] = i < 0 || in_design[std::size_t(j * 160 + i)];
    }
    change_topology(body, keep, {});
    const long long on_design = iterations_from_rest(body, s), on_full = iterations_from_rest(fine_full, s);
    MESSAGE((160 * refinement) << " x " << (100 * refinement) << ": the design from rest " << on_design
                               << " CG iterations, the full domain " << on_full);
    CHECK(double(on_design) <= 1.5 * double(on_full));
  }
}
