// Load cases on the cubic lattice: scenes/3d/design_two_cases.toml, a cantilever loaded at the
// middle of its free end downwards (case "down") or sideways (case "side"), each acting alone.
// The design for both cases must be better in its worst case than either single-load design and
// than the design for the two loads applied together, each design evaluated the same way: every
// case solved alone on it.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/optimizer.h"
#include "tests/load_case_support.h"

using namespace mpstopo;

namespace {

const std::string scene_file = std::string(MPSTOPO_SOURCE_DIR) + "/scenes/3d/design_two_cases.toml";

struct Design {
  Body<double, 3> body;
  double mass_ratio = 0;
};

// Optimises the scene's design: for `cases` when there are two or more, each acting alone; for
// the one case's loads when there is one; for the scene's loads together when there is none.
Design optimised(const Scene& scene, const std::vector<LoadCase>& cases) {
  Body<double, 3> body = build_body<double, 3>(scene);
  OptimizeSettings settings = optimize_settings_of(scene);
  if (cases.size() == 1) test::set_loads(body, cases[0]);
  if (cases.size() >= 2) settings.load_cases = cases;
  const DesignDomain domain(body, settings.frozen_boxes);
  domain.mark_frozen(body);
  const OptimizeResult r = optimize(body, domain, settings, scene.solver.statics);
  REQUIRE(r.converged);
  return {std::move(body), r.design.mass_ratio};
}

}  // namespace

TEST_CASE(
    "3D load cases: the design for two cases beats in its worst case the single-load designs and the loads together" *
    doctest::test_suite("slow")) {
  const Scene scene = load_scene(scene_file);
  const Body<double, 3> full = build_body<double, 3>(scene);
  const std::vector<LoadCase> cases = load_cases(scene, full);
  REQUIRE(cases.size() == 2);
  CHECK(cases[0].name == "down");
  CHECK(cases[1].name == "side");
  // Each case's force on the four cells of the free end's middle, 2e4 N in all.
  for (const LoadCase& c : cases) {
    REQUIRE(c.loads.size() == 4);
    double fy = 0, fz = 0;
    for (const CellLoad& l : c.loads) {
      CHECK(l.i == 23);
      fy += l.y, fz += l.z;
    }
    CHECK(std::abs(fy) + std::abs(fz) == doctest::Approx(2e4));
  }
  const StaticSettings solver = scene.solver.statics;

  const Design both_cases = optimised(scene, cases);
  const Design together = optimised(scene, {});
  const Design down_only = optimised(scene, {cases[0]});
  const Design side_only = optimised(scene, {cases[1]});
  for (const Design* d : {&both_cases, &together, &down_only, &side_only})
    CHECK(d->mass_ratio == doctest::Approx(0.3).epsilon(0.01));

  std::vector<double> c_down, c_side;
  const auto worst = [&](const Design& d, const char* name) {
    const std::vector<double> c = test::case_compliances(d.body, cases, solver);
    MESSAGE(name << ": compliance down " << c[0] << " J, side " << c[1] << " J");
    if (&d == &down_only) c_down = c;
    if (&d == &side_only) c_side = c;
    return *std::max_element(c.begin(), c.end());
  };
  const double w_cases = worst(both_cases, "two cases"), w_together = worst(together, "together"),
               w_down = worst(down_only, "down only"), w_side = worst(side_only, "side only");
  // A single-load design is a plate in its load's plane that the other load bends across; the
  // design for the loads together is a plate in the diagonal plane, which each load alone bends
  // across as well. Measured: worst cases 4.13 J (two cases) against 16.3 J (either single load)
  // and 14.7 J (together). The bound asks for half of that: the two-case design must keep most of
  // its advantage, not merely be ahead.
  CHECK(w_cases < 0.5 * w_down);
  CHECK(w_cases < 0.5 * w_side);
  CHECK(w_cases < 0.5 * w_together);
  // The two cases are the same problem turned by a quarter turn about the beam's axis (the section
  // is square and the loaded cells at its middle), so the single-load designs are each other's
  // images and carry their own and the other's load alike: the optimiser treats y and z the same
  // (measured equal to 6 digits; 1e-3 leaves room for the order of sums).
  CHECK(c_down[0] == doctest::Approx(c_side[1]).epsilon(1e-3));
  CHECK(c_down[1] == doctest::Approx(c_side[0]).epsilon(1e-3));
}
