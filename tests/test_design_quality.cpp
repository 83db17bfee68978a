// The quality of a design, judged by elements no one here wrote: the 80 x 50 cantilever's final
// design (scenes/cantilever_80x50.toml, mpstopo's defaults) against the SIMP reference's 0/1
// design at the same volume (tools/reference/simp.h, the 88-line code's filter radius of 3
// elements), both as CalculiX's bilinear CPS4 elements on their cells.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/optimizer.h"
#include "tests/optimised_scene.h"
#include "tests/readme_figures.h"
#include "tools/cantilever_80x50_elements.h"

using namespace mpstopo;

using cantilever_80x50::nx;
using cantilever_80x50::ny;

TEST_CASE("design quality: the 80 x 50 cantilever within 3 % of SIMP's compliance by CalculiX" *
          doctest::test_suite("slow")) {
  REQUIRE_MESSAGE(calculix::available(), "CalculiX (ccx) is needed: run tools/setup.sh");
  const Scene s = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/cantilever_80x50.toml");
  OptimizeResult r;
  const Body<double, 2> body = test::optimised(s, &r);
  REQUIRE(r.converged);
  // The design's cells (the clamp's columns at x < 0 are the elements' fixed edge).
  std::vector<bool> ours(std::size_t(nx * ny), false);
  for (std::size_t q = 0; q < body.size(); ++q)
    if (body.particles.i[q] >= 0) ours[std::size_t(body.particles.j[q] * nx + body.particles.i[q])] = true;

  const reference::SimpProblem<2> p = cantilever_80x50::simp_problem();
  const reference::SimpResult simp = reference::solve_simp(p);
  const std::vector<bool> theirs =
      reference::attached_to_clamp(p, reference::round_to_volume(simp.density, std::size_t(nx * ny / 2)));

  const auto count = [](const std::vector<bool>& v) { return double(std::count(v.begin(), v.end(), true)); };
  const auto dir =
      std::filesystem::temp_directory_path() / ("mpstopo_design_quality_" + std::to_string(::getpid()));
  const double c_ours = cantilever_80x50::calculix_compliance(ours, dir, "mpstopo");
  const double c_theirs = cantilever_80x50::calculix_compliance(theirs, dir, "simp");
  std::filesystem::remove_all(dir);
  // Volume-normalised: compliance times the volume, both at half the domain.
  const double ratio = (c_ours * count(ours)) / (c_theirs * count(theirs));
  MESSAGE("CalculiX compliance: mpstopo " << c_ours << " at " << count(ours) << " cells, SIMP " << c_theirs
                                          << " at " << count(theirs) << " cells: ratio " << ratio);
  CHECK(count(ours) == doctest::Approx(nx * ny / 2).epsilon(0.005));
  // Measured 37.47 against 37.21 (1.007); the issue asks for 3 %.
  CHECK(ratio <= 1.03);
  CHECK(ratio >= 0.97);  // a design much stiffer than SIMP's would mean a broken evaluation
  // The README's table ("The 80 x 50 benchmark", the CalculiX column) says what was computed.
  const test::Figure simp_readme = test::first_number(
      test::table_cell(test::readme_table_row("### The paper's cases", "SIMP rounded to 0/1"), 2));
  const test::Figure ours_readme = test::first_number(
      test::table_cell(test::readme_table_row("### The paper's cases", "mpstopo, default settings"), 2));
  CHECK_MESSAGE(simp_readme.shows(c_theirs), "README.md says " << simp_readme.value);
  CHECK_MESSAGE(ours_readme.shows(c_ours), "README.md says " << ours_readme.value);
}
