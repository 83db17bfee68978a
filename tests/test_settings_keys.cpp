// The settings' keys, declared once (engine/model/settings_schema.h): the README's tables are
// the schema's, a program's settings get the reader's checks, and a scene's every key lands in
// the struct the schema names.
#include <doctest/doctest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_keys.h"
#include "engine/optimize/optimize_settings.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/static_solver.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the README's key tables are the schema's") {
  std::ifstream in(std::string(MPSTOPO_SOURCE_DIR) + "/README.md");
  REQUIRE(in);
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* table : {"material", "lattice", "solver", "optimize"}) {
    CAPTURE(table);
    const std::string open = std::string("<!-- keys: ") + table + " -->\n";
    const std::size_t at = readme.find(open);
    REQUIRE_MESSAGE(at != std::string::npos, "README.md has no " << open);
    const std::size_t end = readme.find("<!-- end keys -->", at);
    REQUIRE(end != std::string::npos);
    const std::string written = readme.substr(at + open.size(), end - at - open.size());
    // Regenerate with: mpstopo keys TABLE (and paste between the markers).
    CHECK(written == settings_table(table));
  }
}

TEST_CASE("every key of a table is read into the member its schema names") {
  // Each number key written as a value other than its default, each word key as its last word;
  // the struct read back holds them. A key the schema declares and the reader skipped would be
  // refused as unknown; one it read into another member would not read back.
  std::string solver = "[solver]\nanalysis = \"dynamic\"\n";
  for (const auto& k : solver_schema().keys) {
    if (k.key == "analysis") continue;
    if (k.is_words())
      solver += k.key + " = \"" + k.words.back().first + "\"\n";
    else if (k.key == "end_time")
      solver += "end_time = 0.5\n";
    else if (k.key == "output_interval")
      solver += "output_interval = 0.25\n";
    else if (k.range.whole)
      solver += k.key + " = 7\n";
    else
      solver += k.key + " = 0.375\n";
  }
  const Scene s = parse_scene(test::minimal_scene + solver, "scene.toml");
  for (const auto& k : solver_schema().keys) {
    CAPTURE(k.key);
    const double v = k.get(s.solver);
    if (k.key == "analysis")
      CHECK(v == int(Analysis::dynamic));
    else if (k.is_words())
      CHECK(v == k.words.back().second);
    else if (k.key == "end_time")
      CHECK(v == 0.5);
    else if (k.key == "output_interval")
      CHECK(v == 0.25);
    else
      CHECK(v == (k.range.whole ? 7 : 0.375));
  }
  // The keys both solvers read reach both.
  CHECK(s.solver.dynamics.kinematics == Kinematics::small);
  CHECK(s.solver.statics.kinematics == Kinematics::small);
  CHECK(s.solver.dynamics.time_step_factor == 0.375);
  CHECK(s.solver.statics.time_step_factor == 0.375);
}

TEST_CASE("a program's settings get the reader's checks") {
  StaticSettings statics;
  statics.tolerance = 2;
  CHECK(error_of([&] { validate(statics); }) == "[solver] tolerance = 2: expected a number in (0, 1)");
  statics.tolerance = 1e-6;
  statics.max_iterations = 0;
  CHECK(error_of([&] { validate(statics); }) ==
        "[solver] max_iterations = 0: expected a whole number from 1 to 1e15");
  statics.max_iterations = 10;
  statics.method = static_cast<StaticMethod>(7);
  CHECK(error_of([&] { validate(statics); }) ==
        "[solver] method = 7: expected one of \"newton\" | \"dynamic_relaxation\"");

  // The solver itself refuses, before it touches the body.
  Body<double, 2> body = test::rectangle(10, 3);
  statics = StaticSettings{};
  statics.time_step_factor = 0;
  CHECK(error_of([&] { solve_static(body, statics); }) ==
        "[solver] time_step_factor = 0: expected a number in (0, 1]");

  DynamicSettings dynamics;  // end_time is the program's to give
  CHECK(error_of([&] { validate(dynamics); }) ==
        "[solver] end_time = 0: expected a positive number (s) for a dynamic analysis");
  dynamics.end_time = 1;
  dynamics.output_interval = 2;
  CHECK(error_of([&] { validate(dynamics); }) ==
        "[solver] output_interval = 2: expected a positive interval no longer than end_time = 1 s");
  dynamics.output_interval = 0.1;
  CHECK(error_of([&] { validate(dynamics); }).empty());

  Material m;  // E, nu and rho have no default
  CHECK(error_of([&] { validate(m); }) == "[material] young_modulus = 0: expected a positive number (Pa)");

  OptimizeSettings o;
  CHECK(error_of([&] { validate(o); }).empty());  // the automatic filter radius is allowed
  o.rule.filter_radius = -2;
  CHECK(error_of([&] { validate(o); }) == "[optimize] filter_radius = -2: expected a number >= 0 (m)");
  o.rule.filter_radius = automatic_filter_radius;
  o.max_stages = 0;
  CHECK(error_of([&] { validate(o); }) ==
        "[optimize] max_stages = 0: expected a whole number from 1 to 100000");
}

TEST_CASE("the summary echoes every key of the scene's settings") {
  const Scene s = parse_scene(test::minimal_scene + "[optimize]\ntarget_mass_ratio = 0.4\n", "scene.toml");
  const nlohmann::json j = settings_json(s);
  CHECK(j["material"].size() == material_schema().keys.size());
  CHECK(j["solver"].size() == solver_schema().keys.size());
  CHECK(j["optimize"].size() == optimize_settings_schema().keys.size());
  CHECK(j["solver"]["kinematics"] == "finite");
  CHECK(j["solver"]["max_iterations"] == 1000000);
  CHECK(j["optimize"]["target_mass_ratio"] == 0.4);
  CHECK(j["optimize"]["filter_radius"] == "3/40 of the domain's shorter side");
  CHECK(j["lattice"]["surface_correction"] == "directional");
}
