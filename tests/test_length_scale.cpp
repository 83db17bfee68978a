// The design's length scale (issue 20): the distance transform, the stress filter, the births of
// the filtered rule, and designs of one scene that stay the same as the lattice is refined.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/model/connectivity.h"
#include "engine/model/distance_transform.h"
#include "engine/optimize/optimizer.h"
#include "engine/optimize/stress_filter.h"
#include "tests/optimised_scene.h"
#include "tests/test_support.h"
#include "tools/design_metrics.h"

using namespace mpstopo;

TEST_CASE("the distance transform equals the nearest marked cell found by brute force") {
  std::mt19937 rng(3);
  for (const auto& sizes : std::vector<std::tuple<int, int, double>>{
           {1, 1, 1.0}, {7, 5, 0.1}, {40, 30, 0.02}, {33, 17, 0.3}, {12, 9, 0.0}}) {
    // Named copies, not structured bindings: CAPTURE's lambda cannot take those in clang 14.
    const int w = std::get<0>(sizes), h = std::get<1>(sizes);
    const double density = std::get<2>(sizes);
    CAPTURE(w);
    CAPTURE(h);
    CAPTURE(density);
    std::bernoulli_distribution mark(density);
    std::vector<char> marked(std::size_t(w * h));
    for (auto& m : marked) m = mark(rng);
    const std::vector<double> d = squared_distance_to_marked(marked, w, h);
    std::size_t wrong = 0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        double best = no_marked_cell;
        for (int b = 0; b < h; ++b)
          for (int a = 0; a < w; ++a)
            if (marked[std::size_t(b * w + a)])
              best = std::min(best, double((a - i) * (a - i) + (b - j) * (b - j)));
        wrong += d[std::size_t(j * w + i)] != best;  // whole numbers: exact
      }
    CHECK(wrong == 0);
  }
}

namespace {

// The filtered value at the centre column of a vertical bar `width` cells wide on a domain `cells`
// cells wide (the bar in its middle), with the stress 1 in the bar, from the definition: the
// filter is separable and the bar spans the domain's height, so only the sums along x remain.
double bar_value_by_definition(int cells, int width, double radius_cells) {
  const int reach = int(std::floor(1.5 * radius_cells));
  const int first = (cells - width) / 2, centre = first + width / 2;
  double in_bar = 0, in_domain = 0;
  for (int i = std::max(0, centre - reach); i <= std::min(cells - 1, centre + reach); ++i) {
    const double r = double(i - centre) / radius_cells;
    const double w = std::exp(-10.0 / 3.0 * r * r);
    in_domain += w;
    if (i >= first && i < first + width) in_bar += w;
  }
  return in_bar / in_domain;
}

}  // namespace

TEST_CASE("the stress filter: a uniform stress stays, a thin member is diluted as the definition says") {
  const double l0 = 0.01;
  Body<double, 2> full = test::rectangle(40, 12, l0);
  const DesignDomain domain(full, {});
  const StressFilter filter(domain, l0, 4 * l0);
  REQUIRE(filter.active());
  // Uniform stress over the full domain: the weights are normalised over the domain, so every
  // cell keeps it (to the rounding of sums of ~100 terms).
  const CellField uniform = filter.smooth(full, std::vector<double>(full.size(), 1.0));
  double worst = 0;
  for (std::size_t q = 0; q < full.size(); ++q)
    worst = std::max(worst, std::abs(uniform.at(full.particles.i[q], full.particles.j[q]) - 1.0));
  CHECK(worst < 1e-14);
  // Bars of 2 and 8 cells through the height, the rest of the domain empty: the filtered stress
  // at a bar's centre is the share of the weights that fall in it (0.47 and 0.98 here).
  for (const int width : {2, 8}) {
    CAPTURE(width);
    Body<double, 2> bar = full;
    std::vector<bool> keep(bar.size());
    for (std::size_t q = 0; q < bar.size(); ++q)
      keep[q] = bar.particles.i[q] >= (40 - width) / 2 && bar.particles.i[q] < (40 - width) / 2 + width;
    bar.particles.compact(keep);
    bar.rebuild_bonds();
    const CellField f = filter.smooth(bar, std::vector<double>(bar.size(), 1.0));
    const double expected = bar_value_by_definition(40, width, 4.0);
    CHECK(f.at((40 - width) / 2 + width / 2, 6) == doctest::Approx(expected).epsilon(1e-12));
    // An empty cell beside the bar gets a stress of its own, lower than the bar's edge.
    CHECK(f.at((40 - width) / 2 - 1, 6) > 0);
    CHECK(f.at((40 - width) / 2 - 1, 6) < f.at((40 - width) / 2, 6));
  }
  CHECK(bar_value_by_definition(40, 2, 4.0) < 0.5);
  CHECK(bar_value_by_definition(40, 8, 4.0) > 0.95);
}

TEST_CASE("the stress filter is symmetric and does not depend on the number of threads") {
  const double l0 = 0.01;
  Body<double, 2> body = test::rectangle(50, 30, l0);
  const DesignDomain domain(body, {});
  const StressFilter filter(domain, l0, 6 * l0);
  std::vector<double> stress(body.size());
  // A stress symmetric about the vertical mid-line, with a hole-free random texture.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> texture(25 * 30);
  for (double& t : texture) t = u(rng);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const int i = body.particles.i[q], j = body.particles.j[q];
    stress[q] = texture[std::size_t(j * 25 + std::min(i, 49 - i))];
  }
  CellField one;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = filter.smooth(body, stress);
  }
  const CellField many = filter.smooth(body, stress);
  CHECK(one.value == many.value);
  double asymmetry = 0;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 25; ++i)
      asymmetry = std::max(asymmetry, std::abs(many.at(i, j) - many.at(49 - i, j)));
  // The mirrored sums run their taps in the other order: round-off only.
  CHECK(asymmetry < 1e-13);
}

namespace {

// The 80 x 50 benchmark cantilever at a spacing, with the scene's defaults otherwise.
Scene benchmark_cantilever(double spacing) {
  Scene s = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/cantilever_80x50.toml");
  s.lattice.spacing = spacing;
  return s;
}

}  // namespace

TEST_CASE("with the filter, births grow from the material and outrank every removal") {
  const Scene s = benchmark_cantilever(0.5);
  Body<double, 2> body = build_body<double>(s);
  const OptimizeSettings& o = optimize_settings_of(s);
  const DesignDomain domain(body, o.frozen);
  domain.mark_frozen(body);
  Optimizer<double> run(body, domain, o, s.solver.statics);
  std::size_t births_seen = 0;
  for (int stage = 0; stage < 40 && !run.finished(); ++stage) {
    const StagePlan plan = run.plan();
    const StageChanges& c = plan.changes;
    if (!c.born.empty()) {
      births_seen += c.born.size();
      double lowest_birth = std::numeric_limits<double>::infinity(), highest_removal = -lowest_birth;
      for (const LatticeCell& b : c.born) lowest_birth = std::min(lowest_birth, plan.field.at(b.i, b.j));
      for (std::size_t q = 0; q < body.size(); ++q)
        if (!c.keep[q]) highest_removal = std::max(highest_removal, plan.stress[q]);
      CHECK(lowest_birth > highest_removal);
      // Every birth is joined through faces to a particle that stays, through other births.
      std::set<std::pair<int, int>> born;
      for (const LatticeCell& b : c.born) born.insert({b.i, b.j});
      std::set<std::pair<int, int>> reached;
      std::vector<std::pair<int, int>> stack;
      for (const auto& b : born)
        for (const auto& f : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const std::int32_t q = body.index.find(b.first + f.first, b.second + f.second);
          if (q >= 0 && c.keep[std::size_t(q)] && reached.insert(b).second) stack.push_back(b);
        }
      while (!stack.empty()) {
        const auto b = stack.back();
        stack.pop_back();
        for (const auto& f : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const std::pair<int, int> n{b.first + f.first, b.second + f.second};
          if (born.count(n) && reached.insert(n).second) stack.push_back(n);
        }
      }
      CHECK(reached.size() == born.size());
    }
    run.apply(plan);
  }
  MESSAGE(births_seen << " births checked");
  CHECK(births_seen > 0);
}

namespace {

// FNV-1a of the design's cells as "i,j\n" lines in row-major order: a design's fingerprint.
std::uint64_t design_fingerprint(const Body<double, 2>& body) {
  std::vector<std::pair<int, int>> cells;
  for (std::size_t q = 0; q < body.size(); ++q) cells.push_back({body.particles.j[q], body.particles.i[q]});
  std::sort(cells.begin(), cells.end());
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& [j, i] : cells)
    for (const char c : std::to_string(i) + "," + std::to_string(j) + "\n")
      h = (h ^ std::uint8_t(c)) * 1099511628211ull;
  return h;
}

using test::optimised;

}  // namespace

TEST_CASE("filter_radius = 0, von_mises = printed and final_design = last: the designs of 0.5.0") {
  // The fingerprints of the final designs of mpstopo 0.5.0 (8c7994d), which had neither key.
  for (const auto& entry : std::vector<std::pair<std::string, std::uint64_t>>{
           {"cantilever_80x50", 0xf689105891942d7bull}, {"case1_cantilever", 0xf4079a05d4235dd3ull}}) {
    const std::string& scene = entry.first;
    const std::uint64_t fingerprint = entry.second;
    CAPTURE(scene);
    Scene s = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/" + scene + ".toml");
    s.optimize->rule.filter_radius = 0;
    s.optimize->rule.von_mises = BondVonMises::printed;
    s.optimize->final_design = FinalDesign::last;
    CHECK(design_fingerprint(optimised(s)) == fingerprint);
  }
}

namespace {

// A slender cantilever, 100 x 10 cells, clamped at the left, the load over the free end's whole
// height: at the target mass its design oscillates, members cut and regrown, stage after stage.
Scene slender_cantilever(FinalDesign final_design) {
  Scene s = parse_scene(R"(
name = "slender"
units = "none"
[material]
young_modulus = 1.0
poisson_ratio = 0.3
density = 1.0
plane = "stress"
[lattice]
spacing = 1.0
[domain]
boxes = [[-2.0, 0.0, 100.0, 10.0]]
[[support]]
box = [-2.0, 0.0, 0.0, 10.0]
[[load]]
box = [99.0, 0.0, 100.0, 10.0]
force = [0.0, -1.0]
[solver]
kinematics = "small"
[optimize]
target_mass_ratio = 0.5
filter_radius = 0.0
)",
                        "slender.toml");
  s.optimize->final_design = final_design;
  return s;
}

}  // namespace

TEST_CASE("a run ends on the best design it met at the target, not on where the rule drifted") {
  OptimizeResult best_run, last_run;
  optimised(slender_cantilever(FinalDesign::best), &best_run);
  optimised(slender_cantilever(FinalDesign::last), &last_run);
  const double target = 0.5, tolerance = 0.002;  // the optimiser's "at the target": 0.2 % of the cells
  double best = std::numeric_limits<double>::infinity();
  int best_stage = -1;
  for (const StageRecord& r : best_run.history)
    if (std::abs(r.mass_ratio - target) <= tolerance && r.compliance * r.mass_ratio < best)
      best = r.compliance * r.mass_ratio, best_stage = r.stage;
  REQUIRE(best_stage >= 0);
  MESSAGE("best at stage " << best_stage << " of " << best_run.history.size() << ": " << best
                           << "; the last design of a run to the stage limit: "
                           << last_run.design.compliance * last_run.design.mass_ratio);
  CHECK(best_run.design.stage == best_stage);
  CHECK(best_run.stop == StopReason::no_better_design);
  // Ten stages past the best, not the stage limit: the rule no longer drifts on.
  CHECK(best_run.history.back().stage == best_stage + 10);
  // The design is solved again to the scene's tolerance (1e-6 against the stages' 1e-5): its
  // compliance moves by that much, not more.
  CHECK(best_run.design.compliance * best_run.design.mass_ratio == doctest::Approx(best).epsilon(1e-4));
  CHECK(std::abs(best_run.design.mass_ratio - target) <= tolerance);
  // The same rule run to its own end lands on a design at least as compliant (here 10 % more).
  CHECK(last_run.design.stage == last_run.history.back().stage);
  CHECK(last_run.design.compliance * last_run.design.mass_ratio > 1.05 * best);
}

TEST_CASE("the default length scale: the 80 x 50 cantilever has one design at spacings 1 and 0.5 and 0.25" *
          doctest::test_suite("slow")) {
  std::vector<DesignCells> designs;
  for (const double spacing : {1.0, 0.5, 0.25}) {
    const Body<double, 2> body = optimised(benchmark_cantilever(spacing));
    DesignCells cells;
    cells.i.assign(body.particles.i.begin(), body.particles.i.end());
    cells.j.assign(body.particles.j.begin(), body.particles.j.end());
    cells.spacing = spacing;
    designs.push_back(cells);
  }
  const std::size_t holes = metrics::holes(designs[0]);
  MESSAGE("holes: " << holes << ", " << metrics::holes(designs[1]) << ", " << metrics::holes(designs[2]));
  CHECK(holes >= 3);  // a truss, not a plate with a notch
  CHECK(metrics::holes(designs[1]) == holes);
  CHECK(metrics::holes(designs[2]) == holes);
  // On the lattice of spacing 0.5, the design of spacing 0.25 differs in 3 % of the cells
  // (measured; tools/length_scale_study): held at the issue's 5 %. Without the filter it was 17 %.
  const auto grid = [&](std::size_t k) { return metrics::grid_of(designs[k], -2, 0, 82, 50); };
  const double differ = metrics::differing_fraction(grid(1), grid(2), 2);
  MESSAGE("spacing 0.25 against 0.5: " << 100 * differ << " % of the cells differ");
  CHECK(differ <= 0.05);
}

TEST_CASE(
    "with the default filter a domain of shapes and one drawn as a picture reach their targets in one piece" *
    doctest::test_suite("slow")) {
  for (const char* name : {"bracket_shapes", "domain_picture"}) {
    CAPTURE(name);
    const Scene s = load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/" + name + ".toml");
    OptimizeResult r;
    const Body<double, 2> body = optimised(s, &r);
    CHECK(r.converged);
    CHECK(r.design.mass_ratio ==
          doctest::Approx(optimize_settings_of(s).rule.target_mass_ratio).epsilon(0.01));
    CHECK(design_connectivity(body).connected);
    // The frozen material (the bracket's ring, the picture's red pad) is all still there.
    const Body<double, 2> full = build_body<double>(s);
    const DesignDomain domain(full, optimize_settings_of(s).frozen);
    std::size_t frozen_full = 0, frozen_kept = 0;
    for (std::size_t q = 0; q < full.size(); ++q)
      frozen_full += domain.role(full.particles.i[q], full.particles.j[q]) == CellRole::fixed_material;
    for (std::size_t q = 0; q < body.size(); ++q)
      frozen_kept += domain.role(body.particles.i[q], body.particles.j[q]) == CellRole::fixed_material;
    CHECK(frozen_full > 0);
    CHECK(frozen_kept == frozen_full);
  }
}
