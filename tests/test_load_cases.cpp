// Several load cases (issue 10): a cantilever with a downward load at the top corner of its free
// end and one at the bottom corner, each acting alone. The design optimised for both cases must
// be better in its worst case than the design for the two loads applied together and than either
// single-load design, each design evaluated the same way: every case solved alone on it.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/optimizer.h"
#include "tests/load_case_support.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

const std::string scene_file = std::string(MPSTOPO_SOURCE_DIR) + "/scenes/cantilever_two_cases.toml";

struct Design {
  Body<double, 2> body;
  double mass_ratio = 0;
};

// Optimises the scene's design: for its load cases if `with_cases`, else for its loads together.
Design optimised(const Scene& scene, bool with_cases) {
  Body<double, 2> body = build_body<double>(scene);
  OptimizeSettings settings = optimize_settings_of(scene);
  if (with_cases) settings.load_cases = load_cases(scene, body);
  const DesignDomain domain(body, settings.frozen);
  domain.mark_frozen(body);
  const OptimizeResult r = optimize(body, domain, settings, scene.solver.statics);
  REQUIRE(r.converged);
  return {std::move(body), r.design.mass_ratio};
}

// The scene with only the loads of one case (as a scene with no cases). The other loads' cells
// stay material (frozen): every design has both load points, so that every case can act on it.
Scene with_only(const Scene& scene, const std::string& name) {
  Scene s = scene;
  for (const Load<2>& l : scene.conditions<2>().loads)
    if (l.load_case != name) s.optimize->frozen.shapes.push_back(l.box);
  auto& loads = s.conditions<2>().loads;
  loads.erase(
      std::remove_if(loads.begin(), loads.end(), [&](const Load<2>& l) { return l.load_case != name; }),
      loads.end());
  for (Load<2>& l : loads) l.load_case.clear();
  return s;
}

}  // namespace

TEST_CASE(
    "load cases: the design for two cases beats in its worst case the single-load designs and the loads together" *
    doctest::test_suite("slow")) {
  const Scene scene = load_scene(scene_file);
  const Body<double, 2> full = build_body<double>(scene);
  const std::vector<LoadCase> cases = load_cases(scene, full);
  REQUIRE(cases.size() == 2);
  CHECK(cases[0].name == "top");
  CHECK(cases[1].name == "bottom");
  const StaticSettings solver = scene.solver.statics;

  const Design both_cases = optimised(scene, true);
  const Design together = optimised(scene, false);
  const Design top_only = optimised(with_only(scene, "top"), false);
  const Design bottom_only = optimised(with_only(scene, "bottom"), false);
  // Equal mass: each within the optimiser's tolerance of the target (0.2 % of the cells).
  for (const Design* d : {&both_cases, &together, &top_only, &bottom_only})
    CHECK(d->mass_ratio == doctest::Approx(0.5).epsilon(0.005));

  std::vector<double> c_cases;
  const auto worst = [&](const Design& d) {
    const std::vector<double> c = test::case_compliances(d.body, cases, solver);
    MESSAGE("compliance top " << c[0] << ", bottom " << c[1]);
    if (&d == &both_cases) c_cases = c;
    return *std::max_element(c.begin(), c.end());
  };
  const double w_cases = worst(both_cases), w_together = worst(together), w_top = worst(top_only),
               w_bottom = worst(bottom_only);
  MESSAGE("worst-case compliance: two cases " << w_cases << ", together " << w_together << ", top only "
                                              << w_top << ", bottom only " << w_bottom);
  // A single-load design carries the other load on what is left of the structure: hundreds of
  // times the compliance (measured 12 610 against 47).
  CHECK(w_cases < 0.1 * w_top);
  CHECK(w_cases < 0.1 * w_bottom);
  // The two loads are mirror images of each other about the beam's mid-line, and so are the
  // designs, with the symmetric form of (18): the two-case design carries both cases alike, and so
  // does the design for the loads applied together, to within the rule's own scatter (measured
  // 47.21 against 47.04, 0.4 %). (With (18) as printed, whose stress is not mirror-symmetric,
  // the design for the loads together leaned to one side, and lost by 2 %.)
  CHECK(c_cases[0] == doctest::Approx(c_cases[1]).epsilon(1e-6));
  CHECK(w_cases == doctest::Approx(w_together).epsilon(0.01));
}

TEST_CASE("load cases: every load names its case or none does") {
  const std::string head = test::minimal_scene + R"(
[[load]]
box = [0.9, 0, 1, 0.5]
force = [0, -1]
[[load]]
case = "b"
box = [0.9, 0, 1, 0.5]
force = [0, -1]
)";
  std::string message;
  try {
    parse_scene(head, "scene.toml");
  } catch (const InputError& e) {
    message = e.what();
  }
  CHECK_MESSAGE(
      message.find("case = \"b\": expected a case on every [[load]] or on none") != std::string::npos,
      message);
  // The same in a 3D scene, whose loads are read by their own reader.
  const std::string solid = R"(
[material]
young_modulus = 1e9
poisson_ratio = 0.3
density = 1000
[lattice]
dimension = 3
spacing = 0.1
[domain]
boxes = [[0, 0, 0, 1, 0.5, 0.5]]
[[support]]
box = [0, 0, 0, 0.1, 0.5, 0.5]
[[load]]
case = "a"
box = [0.9, 0, 0, 1, 0.5, 0.5]
force = [0, -1, 0]
[[load]]
box = [0.9, 0, 0, 1, 0.5, 0.5]
force = [0, 0, 1]
)";
  message.clear();
  try {
    parse_scene(solid, "solid.toml");
  } catch (const InputError& e) {
    message = e.what();
  }
  // The load without a case is named by its table's line (it has no case to point at).
  CHECK_MESSAGE(message.find("solid.toml:17: [[load]] case: expected a case on every [[load]] or on none "
                             "(the first load has one)") != std::string::npos,
                message);
}
