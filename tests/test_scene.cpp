// Reading scenes: defaults, every key, and messages that name the file, line, key and problem.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include "engine/io/results_io.h"
#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/model/lattice_body.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

const std::string& minimal = test::minimal_scene;

// The message of the InputError that parsing `text` throws ("" if it does not throw).
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "scene.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace

TEST_CASE("a minimal scene takes the documented defaults") {
  const Scene s = parse_scene(minimal, "scene.toml");
  CHECK(s.name == "t");
  CHECK(s.material.thickness == 1.0);
  CHECK(s.material.plane == PlaneModel::strain);
  CHECK(s.lattice.influence_radius == 2.0);
  CHECK(s.lattice.surface_correction == SurfaceCorrection::directional);
  CHECK(s.solver.kinematics() == Kinematics::finite);
  CHECK(s.solver.analysis == Analysis::static_equilibrium);
  CHECK(s.solver.statics.method == StaticMethod::newton);
  CHECK(s.solver.precision == Precision::double_precision);
  CHECK(s.solver.statics.tolerance == 1e-6);
  CHECK(s.solver.statics.max_iterations == 1000000);
  CHECK(s.solver.statics.time_step_factor == 0.5);
  CHECK(s.solver.dynamics.damping_ratio == 0.0);
  REQUIRE(s.domain.shapes.size() == 1);
  CHECK(std::get<mpstopo::Box<2>>(s.domain.shapes[0]).xmax == 1.0);
}

TEST_CASE("every key of the issue's example is read") {
  const std::string text = minimal + R"(
[[support]]
box = [0, 0, 0.1, 0.5]
fix = ["y"]
[[load]]
box = [0.9, 0, 1, 0.5]
traction = [1.0, -2.0]
[[probe]]
name = "tip"
box = [0.9, 0, 1, 0.5]
[solver]
kinematics = "small"
analysis = "dynamic"
tolerance = 1e-8
max_iterations = 50
end_time = 0.5
output_interval = 0.01
time_step_factor = 0.9
damping = 0.05
method = "dynamic_relaxation"
precision = "float"
[optimize]
target_mass_ratio = 0.5
)";
  const Scene s = parse_scene(text, "scene.toml");
  const SceneConditions<2>& c = s.conditions<2>();
  REQUIRE(c.supports.size() == 1);
  CHECK(!(c.supports[0].fix & ParticleFlags<2>::fixed(0)));
  CHECK((c.supports[0].fix & ParticleFlags<2>::fixed(1)) != 0);
  CHECK(!(c.supports[0].fix & ParticleFlags<2>::fixed(2)));
  REQUIRE(c.loads.size() == 1);
  CHECK(c.loads[0].kind == LoadKind::traction);
  CHECK(c.loads[0].value[1] == -2.0);
  REQUIRE(c.probes.size() == 1);
  CHECK(c.probes[0].name == "tip");
  CHECK(s.solver.kinematics() == Kinematics::small);
  CHECK(s.solver.analysis == Analysis::dynamic);
  CHECK(s.solver.statics.max_iterations == 50);
  CHECK(s.solver.dynamics.end_time == 0.5);
  CHECK(s.solver.dynamics.output_interval == 0.01);
  CHECK(s.solver.statics.time_step_factor == 0.9);
  CHECK(s.solver.dynamics.damping_ratio == 0.05);
  CHECK(s.solver.statics.method == StaticMethod::dynamic_relaxation);
  CHECK(s.solver.precision == Precision::single_precision);
}

TEST_CASE("bad input: the message names file, line, key, value and what was expected") {
  SUBCASE("a negative modulus") {
    std::string text = minimal;
    text.replace(text.find("young_modulus = 1e9"), 19, "young_modulus = -5");
    const std::string e = error_of(text);
    CHECK(contains(e, "scene.toml:4"));
    CHECK(contains(e, "[material] young_modulus = -5"));
    CHECK(contains(e, "expected a positive number"));
  }
  SUBCASE("a misspelt key") {
    const std::string e = error_of(minimal + "[solver]\ntolerence = 1e-6\n");
    CHECK(contains(e, "[solver] tolerence"));
    CHECK(contains(e, "no such key here (did you mean tolerance?)"));
  }
  SUBCASE("a misspelt required key is named as misspelt, not as missing") {
    std::string text = minimal;
    text.replace(text.find("poisson_ratio"), 13, "poison_ratio");
    const std::string e = error_of(text);
    CHECK(
        contains(e, "scene.toml:5: [material] poison_ratio: no such key here (did you mean poisson_ratio?)"));
  }
  SUBCASE("a misspelt table and array of tables") {
    CHECK(contains(error_of(minimal + "[solvr]\ntolerance = 1e-6\n"),
                   "[solvr]: no such table here (did you mean [solver]?)"));
    CHECK(contains(error_of(minimal + "[[supports]]\nbox = [0, 0, 1, 1]\n"),
                   "[[supports]]: no such table here (did you mean [[support]]?)"));
    CHECK(contains(error_of(minimal + "[colour]\nred = 1\n"), "[colour]: no such table here (misspelt?)"));
  }
  SUBCASE("an output interval longer than the run") {
    const std::string e =
        error_of(minimal + "[solver]\nanalysis = \"dynamic\"\nend_time = 0.1\noutput_interval = 0.5\n");
    CHECK(contains(e, "output_interval = 0.5: expected an interval no longer than end_time = 0.1 s"));
  }
  SUBCASE("an empty frozen box") {
    const std::string e =
        error_of(minimal + "[optimize]\ntarget_mass_ratio = 0.5\nfrozen = [[0.2, 0, 0.2, 0.5]]\n");
    CHECK(contains(e, "[optimize] frozen"));
    CHECK(contains(e, "(not empty)"));
  }
  SUBCASE("a stage tolerance out of range") {
    const std::string e = error_of(minimal + "[optimize]\ntarget_mass_ratio = 0.5\nstage_tolerance = 0\n");
    CHECK(contains(e, "[optimize] stage_tolerance"));
    CHECK(contains(e, "a number in (0, 1)"));
  }
  SUBCASE("a word that is not one of the choices") {
    const std::string e = error_of(minimal + "[solver]\nkinematics = \"large\"\n");
    CHECK(contains(e, "[solver] kinematics = \"large\""));
    CHECK(contains(e, "\"finite\" | \"small\""));
  }
  SUBCASE("a missing required table") {
    std::string text = minimal;
    text.erase(text.find("[domain]"));
    CHECK(contains(error_of(text), "[domain]"));
  }
  SUBCASE("a load with both force and traction") {
    const std::string e = error_of(minimal + "[[load]]\nbox = [0,0,1,1]\nforce = [1,0]\ntraction = [1,0]\n");
    CHECK(contains(e, "exactly one of force"));
  }
  SUBCASE("a box with min > max") {
    const std::string e = error_of(minimal + "[[probe]]\nname = \"p\"\nbox = [1, 0, 0, 1]\n");
    CHECK(contains(e, "[[probe]] box"));
    CHECK(contains(e, "xmin <= xmax"));
  }
  SUBCASE("a time step factor above the limit") {
    const std::string e = error_of(minimal + "[solver]\ntime_step_factor = 1.5\n");
    CHECK(contains(e, "time_step_factor = 1.5"));
    CHECK(contains(e, "(0, 1]"));
  }
  SUBCASE("Poisson's ratio of 0.5 (incompressible: lambda is infinite)") {
    std::string text = minimal;
    text.replace(text.find("poisson_ratio = 0.25"), 20, "poisson_ratio = 0.5");
    CHECK(contains(error_of(text), "poisson_ratio = 0.5"));
  }
  SUBCASE("dynamic analysis without end_time") {
    CHECK(contains(error_of(minimal + "[solver]\nanalysis = \"dynamic\"\n"), "end_time"));
  }
  SUBCASE("not TOML at all") {
    const std::string e = error_of("name = \n");
    CHECK(contains(e, "scene.toml:1"));
    CHECK(contains(e, "not valid TOML"));
  }
  SUBCASE("a string where a number belongs") {
    CHECK(contains(error_of(minimal + "[solver]\ntolerance = \"small\"\n"), "tolerance = \"small\""));
  }
}

TEST_CASE(
    "a domain too large for the machine, or beyond 32-bit cell indices, is refused before it is built") {
  const auto refusal = [](const std::string& spacing) {
    std::string text = minimal;
    const std::size_t at = text.find("spacing = ");
    text.replace(at, text.find('\n', at) - at, "spacing = " + spacing);
    try {
      build_body<double>(parse_scene(text, "scene.toml"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("built");
  };
  CHECK(contains(refusal("1e-6"), "about 5e+11 particles, needing at least"));
  CHECK(contains(refusal("1e-12"), "a cell index does not fit a 32-bit integer"));
}

TEST_CASE("warnings: keys a static analysis does not read") {
  const Scene s = parse_scene(minimal + "[solver]\nend_time = 1.0\n", "scene.toml");
  REQUIRE(s.warnings.size() == 1);
  CHECK(contains(s.warnings[0], "scene.toml: [solver] end_time is read only by a dynamic analysis"));
  CHECK(parse_scene(minimal, "scene.toml").warnings.empty());
}

TEST_CASE("warnings: a load the supports take, damping on a body without supports") {
  const Scene held = parse_scene(
      minimal + "[[support]]\nbox = [0, 0, 0.1, 0.5]\n[[load]]\nbox = [0, 0, 0.1, 0.5]\nforce = [0, -1]\n",
      "scene.toml");
  const auto w = scene_warnings(held, build_body<double>(held));
  REQUIRE(w.size() == 1);
  CHECK(contains(w[0], "[[load]] #1 box = [0, 0, 0.1, 0.5]: every particle it loads is fixed"));
  const Scene free_body = parse_scene(
      minimal + "[solver]\nanalysis = \"dynamic\"\nend_time = 1.0\ndamping = 0.05\n", "scene.toml");
  const auto d = scene_warnings(free_body, build_body<double>(free_body));
  REQUIRE(d.size() == 1);
  CHECK(contains(d[0], "[solver] damping on a body without supports"));
}

TEST_CASE("warnings in 3D: a load the supports take in its directions, damping on a free body") {
  const std::string solid =
      "name = \"t\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.25\ndensity = 1000\n"
      "[lattice]\ndimension = 3\nspacing = 0.1\n[domain]\nboxes = [[0, 0, 0, 1, 0.5, 0.3]]\n";
  // The support holds x and y only: a load along y on it is taken, one with a z part is not.
  const std::string support = "[[support]]\nbox = [0, 0, 0, 0.1, 0.5, 0.3]\nfix = [\"x\", \"y\"]\n";
  const Scene held = parse_scene(
      solid + support + "[[load]]\nbox = [0, 0, 0, 0.1, 0.5, 0.3]\nforce = [0, -1, 0]\n", "s.toml");
  const auto w = scene_warnings(held, build_body<double, 3>(held));
  REQUIRE(w.size() == 1);
  CHECK(
      contains(w[0], "s.toml: [[load]] #1 box = [0, 0, 0, 0.1, 0.5, 0.3]: every particle it loads is fixed"));
  const Scene pushed = parse_scene(
      solid + support + "[[load]]\nbox = [0, 0, 0, 0.1, 0.5, 0.3]\nforce = [0, -1, 1]\n", "s.toml");
  CHECK(scene_warnings(pushed, build_body<double, 3>(pushed)).empty());
  const Scene free_body =
      parse_scene(solid + "[solver]\nanalysis = \"dynamic\"\nend_time = 1.0\ndamping = 0.05\n", "s.toml");
  const auto d = scene_warnings(free_body, build_body<double, 3>(free_body));
  REQUIRE(d.size() == 1);
  CHECK(contains(d[0], "[solver] damping on a body without supports"));
}

TEST_CASE("a support that selects no particle is an error naming it") {
  const Scene s = parse_scene(minimal + "[[support]]\nbox = [5, 5, 6, 6]\n", "scene.toml");
  try {
    build_body<double>(s);
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(contains(e.what(), "[[support]] #1 box = [5, 5, 6, 6]"));
  }
}

TEST_CASE("a void shape that cuts nothing and a frozen shape that holds nothing are errors naming them") {
  const auto body_error = [](const std::string& text) -> std::string {
    const Scene s = parse_scene(text, "scene.toml");
    try {
      build_body<double>(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  // The minimal scene ends in its [domain] table.
  CHECK(contains(body_error(minimal + "void_boxes = [[0.2, 0.2, 0.4, 0.4], [5, 5, 6, 6]]\n"),
                 "scene.toml: [domain] void shape #2 box = [5, 5, 6, 6]: expected a shape that cuts away"));
  CHECK(contains(body_error(minimal + "void_circles = [[3.0, 3.0, 0.5]]\n"),
                 "void shape #1 circle [3, 3, 0.5]"));
  CHECK(body_error(minimal + "void_boxes = [[0.2, 0.2, 0.4, 0.4]]\n").empty());
  const std::string optimised = minimal +
                                "[[support]]\nbox = [0, 0, 0.1, 0.5]\n[[load]]\nbox = [0.9, 0, 1, 0.1]\n" +
                                "force = [0, -1]\n[optimize]\ntarget_mass_ratio = 0.5\n";
  CHECK(contains(
      body_error(optimised + "frozen = [[0.5, 0.2, 0.6, 0.3], [5.0, 5.0, 6.0, 6.0]]\n"),
      "scene.toml: [optimize] frozen shape #2 box = [5, 5, 6, 6]: expected a shape that contains particle centres"));
  CHECK(contains(body_error(optimised + "frozen_circles = [[3.0, 3.0, 0.5]]\n"),
                 "frozen shape #1 circle [3, 3, 0.5]"));
  CHECK(body_error(optimised + "frozen = [[0.5, 0.2, 0.6, 0.3]]\n").empty());
}

TEST_CASE("every scene under scenes/ is read and builds its body") {
  std::size_t scenes = 0;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(std::string(MPSTOPO_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".toml") continue;
    CAPTURE(entry.path().string());
    const Scene s = load_scene(entry.path().string());
    CHECK((s.lattice.dimension == 3 ? build_body<double, 3>(s).size() : build_body<double>(s).size()) > 0);
    ++scenes;
  }
  MESSAGE(scenes << " scenes");
  CHECK(scenes >= 40);  // 44 today: the walk found the folder
}

TEST_CASE("a 3D scene: boxes of six numbers, forces of three, supports by unknown, tractions on l0^2 faces") {
  const std::string solid =
      "name = \"t\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.25\ndensity = 1000\n"
      "[lattice]\ndimension = 3\nspacing = 0.1\n[domain]\nboxes = [[0, 0, 0, 1, 0.5, 0.3]]\n"
      "void_boxes = [[0.4, 0, 0, 0.6, 0.5, 0.1]]\n";
  const Scene s = parse_scene(solid +
                                  "[[support]]\nbox = [0, 0, 0, 0.1, 0.5, 0.3]\nfix = [\"x\", \"rz\"]\n"
                                  "[[load]]\nbox = [0.9, 0, 0, 1, 0.5, 0.3]\nforce = [0, -10, 3]\n"
                                  "[[load]]\nbox = [0.9, 0, 0, 1, 0.5, 0.1]\ntraction = [0, 0, 100]\n"
                                  "[[probe]]\nname = \"tip\"\nbox = [0.9, 0, 0, 1, 0.5, 0.3]\n",
                              "s");
  CHECK(s.lattice.dimension == 3);
  const Body<double, 3> body = build_body<double, 3>(s);
  CHECK(body.size() == 10 * 5 * 3 - 2 * 5);  // the void box takes the cells of x0 = 0.45, 0.55 at z0 = 0.05
  CHECK(body.stencil().size() == 26);
  double fy = 0, fz = 0;
  int held = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    fy += body.particles.load_y[q], fz += body.particles.load_z[q];
    if (body.particles.flags[q] & ParticleFlags<3>::support) {
      ++held;
      CHECK(int(body.particles.flags[q] & ParticleFlags<3>::support) == (1 | 32));
    }
  }
  CHECK(held == 15);
  CHECK(fy == doctest::Approx(-10));
  CHECK(fz == doctest::Approx(3 + 100 * 0.01 * 5));  // the traction on 5 faces of 0.1 x 0.1
  CHECK(select_probes(s, body).front().particles.size() == 15);
  // The mistakes a user makes with dimensions, named.
  CHECK(contains(error_of(solid + "[[support]]\nbox = [0, 0, 0.1, 0.5]\n"),
                 "[xmin, ymin, zmin, xmax, ymax, zmax]"));
  CHECK(contains(error_of(solid + "[[load]]\nbox = [0.9, 0, 0, 1, 0.5, 0.3]\nforce = [0, -10]\n"),
                 "three numbers [x, y, z]"));
  CHECK(contains(error_of(solid + "[[support]]\nbox = [0, 0, 0, 0.1, 0.5, 0.3]\nfix = [\"theta\"]\n"),
                 "\"rx\", \"ry\", \"rz\""));
}

TEST_CASE("loads: a force is shared, a traction acts on each particle's face") {
  const Scene force = parse_scene(minimal + "[[load]]\nbox = [0.9, 0, 1, 0.5]\nforce = [0, -10]\n", "s");
  const Body<double, 2> a = build_body<double>(force);
  double total = 0;
  int loaded = 0;
  for (std::size_t p = 0; p < a.size(); ++p)
    if (a.particles.load_y[p] != 0) total += a.particles.load_y[p], ++loaded;
  CHECK(loaded == 5);  // the column x0 = 0.95, 5 rows
  CHECK(total == doctest::Approx(-10));
  const Scene traction =
      parse_scene(minimal + "[[load]]\nbox = [0.9, 0, 1, 0.5]\ntraction = [0, -10]\n", "s");
  const Body<double, 2> b = build_body<double>(traction);
  // Each particle of the column x0 = 0.95, and no other, carries the traction on its face l0 x t.
  for (std::size_t p = 0; p < b.size(); ++p) {
    const bool in_box = b.x0(p) > 0.9;
    CHECK(b.particles.load_y[p] == doctest::Approx(in_box ? -10 * 0.1 * 1.0 : 0.0));
    CHECK(b.particles.load_x[p] == 0);
  }
}

namespace {

// The text shortest_text replaced, the definition: %.Ng with the fewest N from 9 to 17 that
// sscanf reads back to the same double.
std::string shortest_by_search(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  double back = 0;
  for (int digits = 9; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    std::sscanf(buf, "%lf", &back);
    if (back == v) break;
  }
  return buf;
}

}  // namespace

TEST_CASE("the result files' numbers: the fewest digits from 9 that read back, the bytes of the search") {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::uint64_t> bits;
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<double> values = {0.0,
                                -0.0,
                                1.0,
                                0.1,
                                1e-5,
                                1e-4,
                                123456789.0,
                                1234567890123.0,
                                0.30000000000000004,
                                5e-324,
                                1.7976931348623157e308,
                                2.2250738585072014e-308,
                                1.0 / 3.0,
                                100.0,
                                1e21,
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity()};
  for (int k = 0; k < 200000; ++k) {
    std::uint64_t b = bits(rng);
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
    values.push_back(unit(rng) * std::pow(10.0, double(k % 41 - 20)));  // the sizes of results
    values.push_back(double(float(unit(rng))));                         // a float run's columns
  }
  std::size_t differ = 0;
  for (const double v : values) differ += shortest_text(v) != shortest_by_search(v);
  CHECK(differ == 0);
}

namespace {

// The parts of a scene's body over a grid of windows, as the ranks of a distributed solve build
// them (build_body_part, the loads shared by the whole body's counts), each against the whole
// body's particles in its window: the same cells in the same order, flags and loads to the bit.
template <int D>
void check_parts(const std::string& scene_file, int cuts) {
  const Scene scene = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/" + scene_file);
  const Body<double, D> whole = build_body<double, D>(scene, BodyBonds::none);
  const std::vector<std::size_t> counts = load_counts(scene, whole);
  LatticeCell lo, hi;
  cell_bounds(whole, lo, hi);
  const auto edge = [&](int a, int b, int n) { return a + int((long long)(b - a + 1) * n / cuts); };
  std::size_t covered = 0, loaded = 0;
  for (int x = 0; x < cuts; ++x)
    for (int y = 0; y < cuts; ++y)
      for (int z = 0; z < (D == 3 ? cuts : 1); ++z) {
        const LatticeCell a{edge(lo.i, hi.i, x), edge(lo.j, hi.j, y), D == 3 ? edge(lo.k, hi.k, z) : 0};
        const LatticeCell b{edge(lo.i, hi.i, x + 1) - 1, edge(lo.j, hi.j, y + 1) - 1,
                            D == 3 ? edge(lo.k, hi.k, z + 1) - 1 : 0};
        const Body<double, D> part = build_body_part<double, D>(scene, a, b, counts);
        std::vector<std::size_t> inside;
        for (std::size_t p = 0; p < whole.size(); ++p) {
          const LatticeCell c = cell_of(whole, p);
          if (c.i >= a.i && c.i <= b.i && c.j >= a.j && c.j <= b.j && c.k >= a.k && c.k <= b.k)
            inside.push_back(p);
        }
        REQUIRE(part.size() == inside.size());
        const auto part_load = load_columns(part.particles);
        const auto whole_load = load_columns(whole.particles);
        for (std::size_t q = 0; q < part.size(); ++q) {
          const std::size_t p = inside[q];
          REQUIRE(cell_of(part, q) == cell_of(whole, p));
          CHECK(part.particles.flags[q] == whole.particles.flags[p]);
          for (std::size_t d = 0; d < part_load.size(); ++d) CHECK((*part_load[d])[q] == (*whole_load[d])[p]);
          loaded += (part.particles.flags[q] & ParticleFlags<D>::loaded) != 0;
        }
        covered += part.size();
      }
  CHECK(covered == whole.size());
  CHECK(loaded > 0);  // the loads were compared, not only zeros
}

}  // namespace

TEST_CASE("a rank's part of a scene's body is the whole body's cells there, loads to the bit") {
  // Circles, a void circle and a void polygon on the square lattice; boxes, a void box and a
  // traction on the cubic one; cut into 3 (x 3 x 3) windows, so that loads and supports straddle them.
  check_parts<2>("scenes/bracket_shapes.toml", 3);
  check_parts<2>("scenes/case2_1.toml", 3);
  check_parts<3>("scenes/3d/design_bracket.toml", 3);
  check_parts<3>("scenes/3d/case2_1.toml", 3);
}
