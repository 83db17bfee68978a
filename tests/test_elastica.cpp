// Large deflection: a cantilever 20 times longer than deep, 10 particles through the depth,
// under a dead tip load, against the elastica.
#include <doctest/doctest.h>

#include "engine/solve/static_solver.h"
#include "tests/readme_figures.h"
#include "tests/test_support.h"
#include "tools/reference/elastica.h"

using namespace mpstopo;

TEST_CASE("the elastica reference reproduces the classical table") {
  // Bisshopp & Drucker (1945): PL^2/EI = 1 -> vertical 0.30172 L, horizontal 0.05643 L.
  const auto tip = reference::elastica_tip(1.0);
  CHECK(-tip.vertical == doctest::Approx(0.30172).epsilon(2e-4));
  CHECK(-tip.horizontal == doctest::Approx(0.05643).epsilon(1e-3));
}

TEST_CASE("large-deflection cantilever against the elastica at PL^2/EI = 1 and 3" * doctest::test_suite("slow")) {
  const double depth = 0.05, length = 20 * depth;
  const int n = 10;
  // The README's figures: horizontal and vertical at PL^2/EI = 1, then at 3.
  const std::vector<test::Figure> readme =
      test::percentages(test::readme_validation_row("elastica, L/H = 20"));
  REQUIRE(readme.size() == 4);
  for (double alpha : {1.0, 3.0}) {
    // The load acts at x_c = L - l0/2 (the loaded column): the elastica of length x_c.
    const double xc = length - 0.5 * depth / n;
    const Material m = test::steel_like();
    const double ei = m.bending_modulus() * depth * depth * depth / 12;
    const double force = -alpha * ei / (xc * xc);
    test::Cantilever beam = test::cantilever(length, depth, n, force);
    StaticSettings s;
    s.kinematics = Kinematics::finite;
    s.tolerance = 1e-8;
    const StaticResult r = solve_static(beam.body, s);
    REQUIRE_MESSAGE(r.converged, r.failure);
    const auto u = test::mean_displacement(beam.body, beam.tip);
    const auto ref = reference::elastica_tip(alpha);
    const double ev = u[1] / (ref.vertical * xc) - 1, eh = u[0] / (ref.horizontal * xc) - 1;
    MESSAGE("PL^2/EI = " << alpha << ": tip (" << u[0] << ", " << u[1] << ") m, elastica ("
                         << ref.horizontal * xc << ", " << ref.vertical * xc << ") m: errors " << 100 * eh
                         << " % horizontal, " << 100 * ev << " % vertical; " << r.iterations
                         << " Newton iterations in " << r.load_steps << " load steps");
    // Held at twice the errors measured (README, "Validation": 1.12 % / 0.80 % at 1, 0.88 % /
    // 0.70 % at 3), so that a twofold loss of accuracy fails; the engine issue asked for 5 %.
    CHECK(std::abs(eh) < (alpha == 1.0 ? 0.0225 : 0.0176));
    CHECK(std::abs(ev) < (alpha == 1.0 ? 0.016 : 0.014));
    const std::size_t at = alpha == 1.0 ? 0 : 2;
    CHECK_MESSAGE(readme[at].shows(100 * eh), "README.md says " << readme[at].value << " %");
    CHECK_MESSAGE(readme[at + 1].shows(100 * ev), "README.md says " << readme[at + 1].value << " %");
  }
}
