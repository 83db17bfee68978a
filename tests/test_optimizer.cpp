// The CA-ESO rule and the compaction on small hand-made lattices, and whole optimisations of a
// small cantilever.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "engine/io/scene_setup.h"
#include "engine/model/connectivity.h"
#include "engine/model/surface_correction.h"
#include "engine/optimize/ca_eso_rule.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "engine/optimize/topology_change.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

// nx x ny particles; the left column supported, particle (nx-1, 0) loaded.
Body<double, 2> plate(int nx, int ny) {
  Body<double, 2> body = test::rectangle(nx, ny, 0.01);
  for (std::size_t p = 0; p < body.size(); ++p) {
    if (body.particles.i[p] == 0) body.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
    if (body.particles.i[p] == nx - 1 && body.particles.j[p] == 0) {
      body.particles.flags[p] |= loaded;
      body.particles.load_y[p] = -1e4;
    }
  }
  return body;
}

std::size_t index_of(const Body<double, 2>& body, int i, int j) { return std::size_t(body.index.find(i, j)); }

std::set<std::pair<int, int>> cells_of(const Body<double, 2>& body) {
  std::set<std::pair<int, int>> out;
  for (std::size_t p = 0; p < body.size(); ++p) out.insert({body.particles.i[p], body.particles.j[p]});
  return out;
}

}  // namespace

TEST_CASE("the CA radius (22): rc0 at full mass, the von Neumann neighbourhood at the target") {
  CHECK(ca_radius(3, 1.0, 0.5) == doctest::Approx(3));
  CHECK(ca_radius(3, 0.5, 0.5) == 1.0);
  CHECK(ca_radius(3, 0.4, 0.5) == 1.0);
  // psi = sqrt((0.75 - 0.5) / 0.5)
  CHECK(ca_radius(3, 0.75, 0.5) == doctest::Approx(std::pow(3.0, std::sqrt(0.5))));
  double last = 4;
  for (double mr = 1.0; mr > 0.5; mr -= 0.05) {
    const double rc = ca_radius(3, mr, 0.5);
    CHECK(rc < last);
    last = rc;
  }
}

TEST_CASE("statistics and threshold (20)-(21): the standard deviation or the printed form") {
  const std::vector<double> s = {1, 2, 3, 4, 100};
  const std::vector<bool> design = {true, true, true, true, false};  // the last is not design
  const StressStatistics a = stress_statistics(s, design, ThresholdForm::standard_deviation);
  CHECK(a.count == 4);
  CHECK(a.mean == doctest::Approx(2.5));
  CHECK(a.std == doctest::Approx(std::sqrt(1.25)));
  CHECK(a.threshold == doctest::Approx(2.5 - std::sqrt(1.25)));
  CHECK(a.relative_std() == doctest::Approx(std::sqrt(1.25) / 2.5));
  const StressStatistics b = stress_statistics(s, design, ThresholdForm::printed);
  CHECK(b.phi == doctest::Approx(std::sqrt(5.0) / 4));  // (1/N) sqrt(sum (s - mean)^2)
}

TEST_CASE("the local rule: removals below the threshold, births within rc at empty design cells") {
  Body<double, 2> body = plate(9, 7);
  const DesignDomain domain(body, {{0.065, 0.0, 0.09, 0.02}});  // cells (6..8, 0..1) frozen
  // Empty cells (4, 3) and (4, 4) so that births are possible.
  std::vector<bool> keep(body.size(), true);
  keep[index_of(body, 4, 3)] = keep[index_of(body, 4, 4)] = false;
  change_topology(body, keep, {});
  // Hand-made stresses: 10 everywhere, low at (2, 5) and (3, 1), high at (4, 2).
  for (std::size_t p = 0; p < body.size(); ++p) body.particles.von_mises[p] = 10;
  body.particles.von_mises[index_of(body, 2, 5)] = 1;
  body.particles.von_mises[index_of(body, 3, 1)] = 2;
  body.particles.von_mises[index_of(body, 0, 3)] = 0;    // a support: never removed
  body.particles.von_mises[index_of(body, 7, 0)] = 0.5;  // frozen: never removed
  body.particles.von_mises[index_of(body, 4, 2)] = 40;
  const auto stress = design_stress(body, StressAverage::paper);
  std::vector<bool> design(body.size());
  for (std::size_t p = 0; p < body.size(); ++p)
    design[p] = domain.removable(body.particles.i[p], body.particles.j[p]);
  const StressStatistics stats = stress_statistics(stress, design, ThresholdForm::standard_deviation);
  RuleSettings rule;
  rule.mass_control = MassControl::none;
  const StageChanges ch = apply_rule(body, domain, stress, stats, 1.0, MassPlan{}, rule);
  for (std::size_t p = 0; p < body.size(); ++p) {
    const bool below = design[p] && stress[p] < stats.threshold;
    CHECK(ch.keep[p] == !below);
  }
  CHECK(!ch.keep[index_of(body, 2, 5)]);
  CHECK(!ch.keep[index_of(body, 3, 1)]);
  CHECK(ch.keep[index_of(body, 0, 3)]);
  CHECK(ch.keep[index_of(body, 7, 0)]);
  // Radius 1 around (4, 2), the only particle above the mean: of its von Neumann cells only
  // (4, 3) is empty.
  REQUIRE(ch.born.size() == 1);
  CHECK(ch.born[0] == LatticeCell{4, 3});
  // Radius 2 reaches (4, 4) too, and no occupied or outside cell.
  const StageChanges wide = apply_rule(body, domain, stress, stats, 2.0, MassPlan{}, rule);
  CHECK(wide.born.size() == 2);
  for (const LatticeCell& c : wide.born) {
    CHECK(body.index.find(c.i, c.j) < 0);
    CHECK(domain.removable(c.i, c.j));
  }
}

TEST_CASE("mass control: the evolution rate, lowest stresses removed first, ties kept together") {
  RuleSettings rule;
  rule.evolution_rate = 0.1;
  const MassPlan above = plan_mass(100, 100, rule);
  CHECK(above.target == 50);
  CHECK(above.next == 90);
  CHECK(above.admission == 10);
  CHECK(plan_mass(55, 100, rule).next == 50);
  CHECK(plan_mass(50, 100, rule).next == 50);
  CHECK(plan_mass(45, 100, rule).next == 50);

  Body<double, 2> body = plate(8, 4);
  const DesignDomain domain(body, {});
  for (std::size_t p = 0; p < body.size(); ++p) body.particles.von_mises[p] = 10 + double(p % 7);
  // Two equal lowest stresses at mirror-like places: both go or both stay.
  body.particles.von_mises[index_of(body, 3, 1)] = body.particles.von_mises[index_of(body, 3, 2)] = 1;
  const auto stress = design_stress(body, StressAverage::paper);
  std::vector<bool> design(body.size());
  for (std::size_t p = 0; p < body.size(); ++p)
    design[p] = domain.removable(body.particles.i[p], body.particles.j[p]);
  const StressStatistics stats = stress_statistics(stress, design, ThresholdForm::standard_deviation);
  MassPlan plan;
  plan.current = 28;
  plan.next = 27;  // one removal asked for
  plan.admission = 0;
  const StageChanges ch = apply_rule(body, domain, stress, stats, 1.0, plan, rule);
  CHECK(ch.removed() == 2);  // the tie at the cut is kept together
  CHECK(!ch.keep[index_of(body, 3, 1)]);
  CHECK(!ch.keep[index_of(body, 3, 2)]);
}

TEST_CASE("compaction: every column moves with its particle, and the bonds equal a fresh build") {
  Body<double, 2> body = test::rectangle(12, 9, 0.01);
  // Tag every column with the particle's cell.
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const double tag = 1000.0 * p.i[q] + p.j[q];
    p.ux[q] = tag, p.uy[q] = tag + 0.1, p.theta[q] = tag + 0.2, p.vx[q] = tag + 0.3, p.vy[q] = tag + 0.4;
    p.omega[q] = tag + 0.5, p.fx[q] = tag + 0.6, p.load_y[q] = tag + 0.7, p.von_mises[q] = tag + 0.8;
    p.flags[q] = std::uint8_t(q % 5);
  }
  const std::vector<std::uint8_t> flags_before(p.flags.begin(), p.flags.end());
  std::vector<std::pair<int, int>> cell_before;
  for (std::size_t q = 0; q < body.size(); ++q) cell_before.push_back({p.i[q], p.j[q]});
  std::vector<bool> keep(body.size(), true);
  for (std::size_t q = 0; q < body.size(); ++q) keep[q] = (q * 7) % 5 != 0;
  std::vector<LatticeCell> born = {{-1, 3}, {12, 0}, {5, 9}};
  const TopologyChange change = change_topology(body, keep, born);
  // Order kept, born at their row-major place.
  for (std::size_t q = 1; q < body.size(); ++q)
    CHECK(LatticeCell{p.i[q - 1], p.j[q - 1]} < LatticeCell{p.i[q], p.j[q]});
  CHECK(change.born.size() == 3);
  for (std::size_t old = 0; old < keep.size(); ++old) {
    const std::int32_t now = change.old_to_new[old];
    CHECK((now >= 0) == bool(keep[old]));
    if (now < 0) continue;
    const std::size_t q = std::size_t(now);
    const double tag = 1000.0 * cell_before[old].first + cell_before[old].second;
    CHECK(p.i[q] == cell_before[old].first);
    CHECK(p.j[q] == cell_before[old].second);
    CHECK(p.vx[q] == tag + 0.3);
    CHECK(p.omega[q] == tag + 0.5);
    CHECK(p.load_y[q] == tag + 0.7);
    CHECK(p.von_mises[q] == tag + 0.8);
    CHECK(p.flags[q] == flags_before[old]);
  }
  // A born particle starts at rest with its surviving neighbours' mean displacement.
  for (std::size_t b : change.born) {
    CHECK(p.vx[b] == 0);
    CHECK(p.load_y[b] == 0);
  }
  // The bond table (and the surface correction) equal one built from scratch.
  Body<double, 2> fresh = body;
  fresh.rebuild_bonds();
  CHECK(std::equal(body.bonds.neighbour.begin(), body.bonds.neighbour.end(), fresh.bonds.neighbour.begin(),
                   fresh.bonds.neighbour.end()));
  CHECK(std::equal(body.bonds.pair_factor.begin(), body.bonds.pair_factor.end(),
                   fresh.bonds.pair_factor.begin(), fresh.bonds.pair_factor.end()));
}

TEST_CASE("a cluster of births starts from its neighbours' state, filled from its rim inwards") {
  // A body in a uniform rigid translation, and a 6 x 6 block of births beside it: most of the
  // block is beyond a bond's reach (2 l0) of the survivors. Every born particle must take the
  // translation (the mean of any neighbours in it), not only the rim (until 0.4.0 the inner
  // ones started at zero: under finite kinematics a strain of order 1 that defeated the warm
  // start of the next solve, measured on the 320 x 200 cantilever).
  Body<double, 2> body = test::rectangle(8, 6, 0.01);
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) p.ux[q] = 0.003, p.uy[q] = -0.002, p.theta[q] = 0;
  std::vector<LatticeCell> born;
  for (int j = 0; j < 6; ++j)
    for (int i = 8; i < 14; ++i) born.push_back({i, j});
  const TopologyChange change = change_topology(body, std::vector<bool>(body.size(), true), born);
  REQUIRE(change.born.size() == 36);
  int far = 0;
  for (std::size_t b : change.born) {
    CHECK(p.ux[b] == doctest::Approx(0.003).epsilon(1e-12));
    CHECK(p.uy[b] == doctest::Approx(-0.002).epsilon(1e-12));
    if (p.i[b] >= 10) ++far;  // no survivor within 2 cells
  }
  CHECK(far == 24);
}

// A block turned rigidly by a large angle (0.6 rad about z on the square lattice; |t| = 0.71 rad
// about (0.3, -0.4, 0.5) on the cubic one) and translated, and a layer of births along its +x
// face, whose neighbours are all on one side. BirthStart::rigid must put each born particle where
// the rigid motion puts its cell (Eigen's rotation, not the engine's formula), to rounding;
// BirthStart::mean is wrong there by the rotation times the mean offset (about 0.7 l0 x 0.6 rad),
// the strain that defeats a finite warm start.
TEST_CASE_TEMPLATE("a birth beside a turned body follows its rigid motion (BirthStart::rigid)", Lattice,
                   test::Square, test::Cubic) {
  constexpr int D = Lattice::dimension;
  const double l0 = 0.01;
  Body<double, D> body(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  if constexpr (D == 2)
    body.fill({{0, 0, 0.08, 0.06}});
  else
    body.fill({0, 0, 0, 0.06, 0.04, 0.03});
  body.rebuild_bonds();
  const Eigen::Vector3d t = D == 2 ? Eigen::Vector3d(0, 0, 0.6) : Eigen::Vector3d(0.3, -0.4, 0.5);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(t.norm(), t.normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(0.004, -0.003, D == 3 ? 0.002 : 0.0);
  const auto rigid = [&](const Eigen::Vector3d& X) -> Eigen::Vector3d {
    return (R - Eigen::Matrix3d::Identity()) * X + shift;
  };
  const auto centre = [&](const Body<double, D>& b, std::size_t q) {
    const auto x = b.reference(q);
    return Eigen::Vector3d(x[0], x[1], D == 3 ? x[D - 1] : 0.0);
  };
  const int nx = D == 2 ? 8 : 6, ny = D == 2 ? 6 : 4, nz = D == 2 ? 1 : 3;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const Eigen::Vector3d u = rigid(centre(body, q));
    const auto state = state_columns(body.particles);
    for (int d = 0; d < D; ++d) (*state[std::size_t(d)])[q] = u[d];
    if constexpr (D == 2)
      body.particles.theta[q] = t[2];
    else
      body.particles.tx[q] = t[0], body.particles.ty[q] = t[1], body.particles.tz[q] = t[2];
  }
  std::vector<LatticeCell> born;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) born.push_back({nx, j, k});
  const std::vector<bool> keep(body.size(), true);

  for (const BirthStart start : {BirthStart::rigid, BirthStart::mean}) {
    CAPTURE(int(start));
    Body<double, D> next = body;
    const TopologyChange change = change_topology(next, keep, born, start);
    REQUIRE(change.born.size() == born.size());
    double worst_u = 0, worst_rotation = 0;
    for (const std::size_t b : change.born) {
      const Eigen::Vector3d expected = rigid(centre(next, b));
      const auto state = state_columns(next.particles);
      for (int d = 0; d < D; ++d)
        worst_u = std::max(worst_u, std::abs((*state[std::size_t(d)])[b] - expected[d]));
      for (int d = D; d < int(state.size()); ++d)
        worst_rotation =
            std::max(worst_rotation, std::abs((*state[std::size_t(d)])[b] - t[D == 2 ? 2 : d - D]));
    }
    // The rotation is the neighbours' (all equal) either way.
    CHECK(worst_rotation < 1e-14);
    if (start == BirthStart::rigid)
      CHECK(worst_u < 1e-15);  // m: rounding of displacements of 0.05 m, two formulas' orders
    else
      CHECK(worst_u > 0.1 * l0);
  }
}

TEST_CASE("clean-up: islands, hinges and chains go, rigid parts stay") {
  // A supported block, a block joined to it at one corner particle (a hinge), a chain one
  // particle wide, and an island.
  Body<double, 2> body(test::steel_like(), 0.01, 2.0, SurfaceCorrection::directional);
  body.fill({{0, 0, 0.05, 0.05}});        // cells (0..4, 0..4): supported block
  body.fill({{0.05, 0.05, 0.09, 0.09}});  // cells (5..8, 5..8): touches (4, 4) at a corner only
  body.fill({{0.05, 0.0, 0.10, 0.01}});   // cells (5..9, 0): a chain off the block's bottom row
  body.fill({{0.2, 0.2, 0.23, 0.23}});    // an island
  body.rebuild_bonds();
  for (std::size_t p = 0; p < body.size(); ++p)
    if (body.particles.i[p] == 0) body.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
  const DesignDomain domain(body, {});
  const auto attached = rigidly_attached(body);
  for (std::size_t p = 0; p < body.size(); ++p) {
    const int i = body.particles.i[p], j = body.particles.j[p];
    // The chain's first particle makes a triangle with the block's edge (4, 0)-(4, 1): it is
    // held; the rest of the chain hangs on single bonds.
    const bool held = (i <= 4 && j <= 4) || (i == 5 && j == 0);
    INFO("cell (" << i << ", " << j << ")");
    CHECK(attached[p] == held);
  }
  const std::size_t removed = remove_unsupported_and_mechanisms(body, domain);
  CHECK(removed == 16 + 4 + 9);
  CHECK(body.size() == 26);
}

namespace {

Scene small_cantilever(double force) {
  Scene s = parse_scene(R"(
name = "small"
[material]
young_modulus = 100e9
poisson_ratio = 0.3
density = 5000
[lattice]
spacing = 0.01
[domain]
boxes = [[-0.02, 0, 0.3, 0.15]]
[[support]]
box = [-0.02, 0, 0, 0.15]
[[load]]
box = [0.29, 0.07, 0.3, 0.08]
force = [0, -1]
[solver]
kinematics = "small"
[optimize]
target_mass_ratio = 0.5
)",
                        "small.toml");
  s.conditions<2>().loads[0].value[1] = force;
  return s;
}

Body<double, 2> optimise(const Scene& scene, OptimizeResult& result) {
  Body<double, 2> body = build_body<double>(scene);
  const OptimizeSettings settings = optimize_settings_of(scene);
  const DesignDomain domain(body, settings.frozen);
  StaticSettings solver;
  solver.kinematics = scene.solver.kinematics();
  result = optimize(body, domain, settings, solver);
  return body;
}

}  // namespace

TEST_CASE("a whole optimisation lands on the target mass, in one connected piece, every solve converged") {
  OptimizeResult r;
  const Body<double, 2> body = optimise(small_cantilever(-1e5), r);
  MESSAGE("stages " << r.history.size() << ", stop: " << r.stop_reason << ", mass ratio "
                    << r.design.mass_ratio << ", relative std " << r.history.front().stress.relative_std()
                    << " -> " << r.design.stress.relative_std());
  CHECK(r.converged);
  CHECK(std::abs(r.design.mass_ratio - 0.5) <= 0.01);
  CHECK((r.stop == StopReason::settled || r.stop == StopReason::repeated));
  CHECK(r.stop_reason == stop_word(r.stop));
  const auto reached = connected_to_supports(body);
  CHECK(std::all_of(reached.begin(), reached.end(), [](bool b) { return b; }));
  const auto attached = rigidly_attached(body);
  CHECK(std::all_of(attached.begin(), attached.end(), [](bool b) { return b; }));
  for (const StageRecord& s : r.history) CHECK(s.converged);
}

TEST_CASE("stage by stage: plan and apply give the design of optimize, and planning does not change it") {
  const Scene scene = small_cantilever(-1e5);
  OptimizeResult whole;
  const Body<double, 2> reference = optimise(scene, whole);

  Body<double, 2> body = build_body<double>(scene);
  const OptimizeSettings& settings = optimize_settings_of(scene);
  const DesignDomain domain(body, settings.frozen);
  StaticSettings solver;
  solver.kinematics = scene.solver.kinematics();
  int observed = 0;
  Optimizer<double> run(body, domain, settings, solver,
                        [&](const StageRecord& r, const Body<double, 2>&) { CHECK(r.stage == observed++); });
  while (!run.finished()) {
    const StagePlan first = run.plan();
    const StagePlan again = run.plan();  // a plan reads the design; it does not move it
    CHECK(first.stop == again.stop);
    CHECK(first.changes.keep == again.changes.keep);
    CHECK(first.changes.born == again.changes.born);
    if (first.stop == StopReason::running) {
      // The next design the stage would solve: the plan's removals gone, its births there.
      const Body<double, 2> next = run.next_design(first, 1.0);
      CHECK(next.size() <= body.size() - first.changes.removed() + first.changes.born.size());
    }
    run.apply(first);
  }
  CHECK(run.result().stop == whole.stop);
  CHECK(run.result().stop_reason == whole.stop_reason);
  CHECK(run.result().history.size() == whole.history.size());
  CHECK(observed == int(whole.history.size()));
  CHECK(cells_of(body) == cells_of(reference));
}

TEST_CASE("small kinematics is scale-free: a load 100 times larger gives the same topology") {
  OptimizeResult a, b;
  const Body<double, 2> small = optimise(small_cantilever(-1e5), a);
  const Body<double, 2> large = optimise(small_cantilever(-1e7), b);
  CHECK(a.history.size() == b.history.size());
  CHECK(cells_of(small) == cells_of(large));
}

namespace {

Scene scene_file(const std::string& name) {
  return load_scene(std::string(MPSTOPO_SOURCE_DIR) + "/scenes/" + name);
}

// The load-point deflection of `design` (its cells) under the loads of `scene`.
double deflection_under(const Body<double, 2>& design, const Scene& scene) {
  Body<double, 2> body = build_body<double>(scene);
  const auto cells = cells_of(design);
  std::vector<bool> keep(body.size());
  for (std::size_t p = 0; p < body.size(); ++p)
    keep[p] = cells.count({body.particles.i[p], body.particles.j[p]}) > 0;
  change_topology(body, keep, {});
  StaticSettings s;
  s.kinematics = Kinematics::finite;
  REQUIRE(solve_static(body, s).converged);
  return probe_displacement(body, select_probes(scene, body)[0])[1];
}

}  // namespace

// No comma in the name of a "slow" test: CTest's label discovery splits at it and loses the label.
TEST_CASE("finite kinematics: Case 2.1 and 2.3 differ and each design is best under its own load" *
          doctest::test_suite("slow")) {
  OptimizeResult a, b;
  const Scene low = scene_file("case2_1.toml"), high = scene_file("case2_3.toml");
  const Body<double, 2> d_low = optimise(low, a), d_high = optimise(high, b);
  REQUIRE(a.converged);
  REQUIRE(b.converged);
  CHECK(std::abs(a.design.mass_ratio - b.design.mass_ratio) < 0.01);  // equal mass
  const auto ca = cells_of(d_low), cb = cells_of(d_high);
  std::size_t differ = 0;
  for (const auto& c : ca) differ += cb.count(c) == 0;
  MESSAGE("designs at 10 and 200 MN/m^2 differ in " << differ << " of " << ca.size() << " cells");
  // Measured: about two thirds. A quarter is far beyond what a rounding could move (the
  // small-kinematics designs of two loads differ in no cell at all).
  CHECK(differ > ca.size() / 4);
  const double ll = deflection_under(d_low, low), lh = deflection_under(d_low, high);
  const double hl = deflection_under(d_high, low), hh = deflection_under(d_high, high);
  MESSAGE("load-point deflection (m): design 2.1 "
          << ll << " (its load), " << lh << " (200 MN/m^2); design 2.3 " << hl << " (10 MN/m^2), " << hh
          << " (its load)");
  CHECK(std::abs(ll) < std::abs(hl));  // each design is stiffer under its own design load
  CHECK(std::abs(hh) < std::abs(lh));
}
