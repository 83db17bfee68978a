// Symmetric designs (issue 10): with [optimize] symmetry, the design is mirror-symmetric about the
// domain's mid-lines under loads that are not, cell for cell where the domain is symmetric (away
// from the supports and loads whose images are design cells).
#include <doctest/doctest.h>

#include <set>
#include <string>
#include <tuple>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/design_symmetry.h"
#include "engine/optimize/optimizer.h"

using namespace mpstopo;

namespace {

// A beam of 40 x 20 cells: clamped on the left (symmetry y) or on two bottom corners (symmetry x,
// xy), one downward load off every mid-line.
std::string beam(const std::string& symmetry, bool clamped) {
  std::string s = R"(
name = "beam"
units = "none"
[material]
young_modulus = 1.0
poisson_ratio = 0.3
density = 1.0
plane = "stress"
[lattice]
spacing = 1.0
[domain]
boxes = [[0, 0, 40, 20]]
)";
  s += clamped ? "[[support]]\nbox = [0, 0, 1, 20]\n"
               : "[[support]]\nbox = [0, 0, 1, 1]\n[[support]]\nbox = [39, 0, 40, 1]\n";
  s += clamped ? "[[load]]\nbox = [39, 18, 40, 20]\nforce = [0, -1]\n"
               : "[[load]]\nbox = [13, 19, 15, 20]\nforce = [0, -1]\n";
  s += "[solver]\nkinematics = \"small\"\n[optimize]\ntarget_mass_ratio = 0.5\nsymmetry = \"" + symmetry +
       "\"\n";
  return s;
}

struct Outcome {
  std::size_t asymmetric = 0, compared = 0;
  double mass_ratio = 0;
};

// The design's asymmetry under the mirrors of `compared_with`.
Outcome optimise(const std::string& text, Symmetry compared_with) {
  const Scene scene = parse_scene(text, "beam.toml");
  Body<double, 2> body = build_body<double>(scene);
  const OptimizeSettings& settings = optimize_settings_of(scene);
  const DesignDomain domain(body, settings.frozen);
  domain.mark_frozen(body);
  const OptimizeResult r = optimize(body, domain, settings, scene.solver.statics);
  REQUIRE(r.converged);
  const DesignSymmetry symmetry(compared_with, domain);
  std::set<LatticeCell> design;
  for (std::size_t q = 0; q < body.size(); ++q) design.insert({body.particles.i[q], body.particles.j[q]});
  Outcome out;
  out.mass_ratio = r.design.mass_ratio;
  // Where the domain is not symmetric (a support or load whose image is a design cell), the cells
  // that hold it rigidly may stay without their images, and an image grown alone is cleaned up:
  // the pairs within the stencil's reach (2 cells) of such a cell are not compared.
  const auto near_odd = [&](int i, int j) {
    for (int dj = -2; dj <= 2; ++dj)
      for (int di = -2; di <= 2; ++di) {
        const CellRole role = domain.role(i + di, j + dj);
        if (role == CellRole::design || role == CellRole::outside) continue;
        for (const LatticeCell& m : symmetry.images(i + di, j + dj))
          if (domain.role(m.i, m.j) != role) return true;
      }
    return false;
  };
  // Every other design cell whose images are design cells too: present exactly when they are.
  for (int j = domain.jmin(); j <= domain.jmax(); ++j)
    for (int i = domain.imin(); i <= domain.imax(); ++i) {
      if (!domain.removable(i, j) || near_odd(i, j)) continue;
      for (const LatticeCell& m : symmetry.images(i, j)) {
        if (!domain.removable(m.i, m.j) || near_odd(m.i, m.j)) continue;
        ++out.compared;
        out.asymmetric += design.count({i, j}) != design.count(m);
      }
    }
  return out;
}

}  // namespace

TEST_CASE("symmetry: the design is mirror-symmetric under a load off the mid-lines" *
          doctest::test_suite("slow")) {
  const std::vector<std::tuple<std::string, Symmetry, bool>> runs{
      {"y", Symmetry::y, true}, {"x", Symmetry::x, false}, {"xy", Symmetry::xy, false}};
  for (const auto& run : runs) {
    // Named copies, not structured bindings: CAPTURE's lambda cannot take those in clang 14.
    const std::string& name = std::get<0>(run);
    const Symmetry symmetry = std::get<1>(run);
    const bool clamped = std::get<2>(run);
    CAPTURE(name);
    const Outcome o = optimise(beam(name, clamped), symmetry);
    CHECK(o.mass_ratio == doctest::Approx(0.5).epsilon(0.01));
    CHECK(o.compared > 0);
    CHECK(o.asymmetric == 0);
  }
  // Without the constraint the design follows the load off the mid-line: the check above can fail.
  const Outcome free = optimise(beam("none", false), Symmetry::x);
  MESSAGE("without symmetry, " << free.asymmetric << " of " << free.compared << " mirrored pairs differ");
  CHECK(free.asymmetric > 0);
}

TEST_CASE("symmetry: images about the domain's mid-lines") {
  const Scene scene = parse_scene(beam("xy", false), "beam.toml");
  const Body<double, 2> body = build_body<double>(scene);
  const DesignDomain domain(body, optimize_settings_of(scene).frozen);
  const DesignSymmetry xy(Symmetry::xy, domain);
  // Cells 0..39 x 0..19: the images of (3, 5) are (36, 5), (3, 14) and (36, 14).
  CHECK(xy.images(3, 5) == std::vector<LatticeCell>{{36, 5}, {3, 14}, {36, 14}});
  CHECK(DesignSymmetry(Symmetry::x, domain).images(3, 5) == std::vector<LatticeCell>{{36, 5}});
  CHECK(DesignSymmetry(Symmetry::y, domain).images(3, 5) == std::vector<LatticeCell>{{3, 14}});
  // The beam's box is symmetric; with one more box on the right it is not: cells without images.
  CHECK(xy.unmatched_cells() == 0);
  Body<double, 2> wider = build_body<double>(scene);
  wider.fill({{40, 0, 42, 3}});
  wider.rebuild_bonds();
  CHECK(DesignSymmetry(Symmetry::x, DesignDomain(wider, {})).unmatched_cells() > 0);
}
