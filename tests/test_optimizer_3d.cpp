// The optimiser on the cubic lattice: the 2D code of the rule, compaction, clean-up and stages over
// a Body<Real, 3>. Compaction against a fresh build, the rigidity of the clean-up, the filter and distance
// transform against brute force, and whole designs: on the target mass, attached, better than a
// prismatic beam of the same mass, symmetric where the problem is, and the same on any number of
// threads.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/model/conditions.h"
#include "engine/model/connectivity.h"
#include "engine/model/distance_transform.h"
#include "engine/model/energy.h"
#include "engine/model/lattice_body.h"
#include "engine/optimize/design_symmetry.h"
#include "engine/optimize/optimizer.h"
#include "engine/optimize/stress_filter.h"
#include "engine/optimize/topology_change.h"
#include "engine/solve/static_solver.h"
#include "tests/test_support_3d.h"

using namespace mpstopo;

namespace {

constexpr double l0 = 0.01;

// A cantilever of nx x ny x nz cells held at x = 0 and loaded down along its free end's lower edge
// (every particle of the last column's lowest row, across the width).
Body<double, 3> cantilever(int nx, int ny, int nz, double force) {
  Body<double, 3> body = test::block(nx, ny, nz, l0);
  fix(body, Box<3>{0, 0, 0, 0.5 * l0, ny * l0, nz * l0});
  apply_force(body, Box<3>{(nx - 0.5) * l0, 0, 0, nx * l0, 0.5 * l0, nz * l0}, {0, -force, 0});
  return body;
}

StaticSettings small_statics() {
  StaticSettings s;
  s.kinematics = Kinematics::small;
  s.tolerance = 1e-6;
  return s;
}

}  // namespace

TEST_CASE("3D compaction: columns move with their particles, and the bonds equal a fresh build") {
  Body<double, 3> body = test::block(6, 5, 4, l0);
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const double tag = 10000.0 * p.i[q] + 100.0 * p.j[q] + p.k[q];
    p.ux[q] = tag, p.uz[q] = tag + 0.1, p.tx[q] = tag + 0.2, p.load_z[q] = tag + 0.3;
  }
  std::vector<bool> keep(body.size(), true);
  for (std::size_t q = 0; q < body.size(); ++q) keep[q] = (q * 7) % 5 != 0;
  std::vector<LatticeCell> before;
  for (std::size_t q = 0; q < body.size(); ++q) before.push_back(cell_of(body, q));
  const std::vector<LatticeCell> born = {{6, 0, 0}, {2, 5, 3}, {-1, 2, 1}, {3, 3, 4}};
  const TopologyChange change = change_topology(body, keep, born);
  for (std::size_t q = 1; q < body.size(); ++q) CHECK(cell_of(body, q - 1) < cell_of(body, q));
  CHECK(change.born.size() == born.size());
  for (std::size_t old = 0; old < keep.size(); ++old) {
    const std::int32_t now = change.old_to_new[old];
    CHECK((now >= 0) == bool(keep[old]));
    if (now < 0) continue;
    const std::size_t q = std::size_t(now);
    const LatticeCell c = before[old];
    const double tag = 10000.0 * c.i + 100.0 * c.j + c.k;
    CHECK(cell_of(body, q) == c);
    CHECK(p.uz[q] == tag + 0.1);
    CHECK(p.load_z[q] == tag + 0.3);
  }
  for (const std::size_t b : change.born) {
    CHECK(p.load_z[b] == 0);
    CHECK(p.qw[b] == 1);  // at rest: the identity rotation
  }
  Body<double, 3> fresh = body;
  fresh.rebuild_bonds();
  CHECK(body.bonds.neighbour == fresh.bonds.neighbour);
  CHECK(body.bonds.pair_factor == fresh.bonds.pair_factor);
}

TEST_CASE("3D clean-up: a plate one cell thick and a cube hanging by an edge go, the block stays") {
  // A 4 x 4 x 4 block held at x = 0, with a one-cell-thick plate beside it, and a 2 x 2 x 2 cube
  // that touches the block along one edge only. The plate's first column is bonded to two layers
  // of the block (three directions that span space): attached; the rest of the plate lies in one
  // plane with it, and the cube meets the block along a line: not attached.
  Body<double, 3> body(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  body.fill({0, 0, 0, 4 * l0, 4 * l0, 4 * l0});
  body.fill({4 * l0, 0, 0, 7 * l0, 4 * l0, 1 * l0});            // the plate, z in [0, l0)
  body.fill({4 * l0, 4 * l0, 2 * l0, 6 * l0, 6 * l0, 4 * l0});  // the cube on the block's edge
  body.rebuild_bonds();
  fix(body, Box<3>{0, 0, 0, 0.5 * l0, 4 * l0, 4 * l0});
  const std::vector<bool> attached = rigidly_attached(body);
  std::size_t block = 0, plate = 0, cube = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const LatticeCell c = cell_of(body, q);
    if (c.i < 4) {
      CHECK(attached[q]);
      ++block;
    } else if (c.j < 4) {
      CHECK(attached[q] == (c.i == 4));
      ++plate;
    } else {
      CHECK(!attached[q]);  // joined through one line of particles: it would turn about it
      ++cube;
    }
  }
  CHECK(block == 64);
  CHECK(plate == 12);
  CHECK(cube == 8);
  // Joined through faces all the same: that is connectivity, not rigidity.
  const std::vector<bool> faces = joined_through_faces(body);
  CHECK(std::count(faces.begin(), faces.end(), true) == 64 + 12);

  // A block held along one edge only (a bearing: a line of clamped particles) is anchored by it,
  // as a clamped particle's rotation holds its bonds: all of it attached.
  Body<double, 3> beam = test::block(6, 3, 3, l0);
  fix(beam, Box<3>{0, 0, 0, 0.5 * l0, 0.5 * l0, 3 * l0});
  const std::vector<bool> held = rigidly_attached(beam);
  CHECK(std::all_of(held.begin(), held.end(), [](bool a) { return a; }));
}

TEST_CASE("3D distance transform and filter: equal to brute force") {
  const int w = 9, h = 7, d = 5;
  std::vector<char> marked(std::size_t(w * h * d), 0);
  const std::vector<std::array<int, 3>> marks = {{0, 0, 0}, {8, 6, 4}, {4, 2, 3}};
  for (const auto& m : marks) marked[std::size_t((m[2] * h + m[1]) * w + m[0])] = 1;
  const std::vector<double> dist = squared_distance_to_marked(marked, w, h, d);
  double worst = 0;
  for (int k = 0; k < d; ++k)
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        double best = 1e300;
        for (const auto& m : marks)
          best = std::min(
              best, double((i - m[0]) * (i - m[0]) + (j - m[1]) * (j - m[1]) + (k - m[2]) * (k - m[2])));
        worst = std::max(worst, std::abs(dist[std::size_t((k * h + j) * w + i)] - best));
      }
  CHECK(worst == 0);

  // The separable filter of a stress field on a block equals the direct weighted mean.
  Body<double, 3> body = test::block(8, 6, 5, l0);
  const DesignDomain domain(body, {});
  const double radius = 2.2 * l0;
  const StressFilter filter(domain, l0, radius);
  REQUIRE(filter.active());
  std::vector<double> stress(body.size());
  for (std::size_t q = 0; q < body.size(); ++q) stress[q] = std::sin(0.7 * q) + 2;
  const CellField field = filter.smooth(body, stress);
  const int reach = int(std::floor(1.5 * radius / l0));
  double worst_field = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const LatticeCell c = cell_of(body, q);
    double sum = 0, weights = 0;
    for (std::size_t r = 0; r < body.size(); ++r) {
      const LatticeCell e = cell_of(body, r);
      const int di = std::abs(e.i - c.i), dj = std::abs(e.j - c.j), dk = std::abs(e.k - c.k);
      if (di > reach || dj > reach || dk > reach) continue;
      const double w2 = std::exp(-10.0 / 3.0 * (di * di + dj * dj + dk * dk) * l0 * l0 / (radius * radius));
      sum += w2 * stress[r], weights += w2;
    }
    worst_field = std::max(worst_field, std::abs(field.at(c) - sum / weights));
  }
  CHECK(worst_field < 1e-13);
}

TEST_CASE(
    "a 3D cantilever design: on the target and attached and better than a beam of its mass and symmetric in z" *
    doctest::test_suite("slow") * doctest::timeout(300)) {
  const int nx = 24, ny = 12, nz = 6;
  const double force = 2e4;
  OptimizeSettings settings;
  settings.rule.target_mass_ratio = 0.5;
  settings.rule.filter_radius = 1.6 * l0;
  settings.max_stages = 60;
  const auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    Body<double, 3> body = cantilever(nx, ny, nz, force);
    const DesignDomain domain(body, {});
    domain.mark_frozen(body);
    const OptimizeResult result = optimize(body, domain, settings, small_statics());
    return std::pair{result, body};
  };
  const auto [result, design] = run(2);
  MESSAGE("3D cantilever: " << result.stop_reason << " after " << result.history.size() << " stages, mass "
                            << result.design.mass_ratio << ", compliance " << result.design.compliance);
  CHECK(result.converged);
  const Body<double, 3> full = cantilever(nx, ny, nz, force);
  const DesignDomain domain(full, {});
  const double cells = double(domain.structural_cells());
  // On the target, within the optimiser's tolerance (0.2 % of the cells, at least one).
  CHECK(std::abs(result.design.mass_ratio - 0.5) <= std::max(1.0, 0.002 * cells) / cells + 1e-12);
  // Every particle rigidly attached; every loaded particle still there.
  const std::vector<bool> attached = rigidly_attached(design);
  CHECK(std::all_of(attached.begin(), attached.end(), [](bool a) { return a; }));
  std::size_t loaded = 0;
  for (std::size_t q = 0; q < design.size(); ++q)
    loaded += (design.particles.flags[q] & ParticleFlags<3>::loaded) != 0;
  CHECK(loaded == std::size_t(nz));
  // A prismatic beam of the same mass (the middle half of the depth, the load on its lowest row)
  // is several times softer: the design puts its material where the bending is.
  Body<double, 3> beam(test::steel_like(), l0, 2.0, SurfaceCorrection::directional);
  beam.fill({0, 3 * l0, 0, nx * l0, 9 * l0, nz * l0});
  beam.rebuild_bonds();
  fix(beam, Box<3>{0, 0, 0, 0.5 * l0, ny * l0, nz * l0});
  apply_force(beam, Box<3>{(nx - 0.5) * l0, 3 * l0, 0, nx * l0, 3.5 * l0, nz * l0}, {0, -force, 0});
  REQUIRE(solve_static(beam, small_statics()).converged);
  const double beam_compliance = load_work(beam);
  MESSAGE("beam of the same mass: compliance " << beam_compliance);
  CHECK(result.design.compliance < 0.6 * beam_compliance);
  // Symmetric about the mid-plane in z, as the problem is: each cell's mirror image is there.
  std::map<LatticeCell, bool> cells_of_design;
  for (std::size_t q = 0; q < design.size(); ++q) cells_of_design[cell_of(design, q)] = true;
  std::size_t mirrored = 0;
  for (const auto& [c, present] : cells_of_design)
    mirrored += cells_of_design.count({c.i, c.j, nz - 1 - c.k});
  CHECK(double(mirrored) >= 0.98 * double(design.size()));  // measured: all of them
  // The same design on one thread.
  const auto [one, design_one] = run(1);
  CHECK(one.history.size() == result.history.size());
  CHECK(design_one.size() == design.size());
  bool same = design_one.size() == design.size();
  for (std::size_t q = 0; same && q < design.size(); ++q) same = cell_of(design, q) == cell_of(design_one, q);
  CHECK(same);
}

TEST_CASE(
    "3D symmetry about the mid-plane normal to z: a design under a load on one side only stays mirrored" *
    doctest::test_suite("slow")) {
  // The load on the free end's lowest corner cell at k = 0 only: without the mirror the design
  // leans to that side; with symmetry = "z" each cell's image in k is there.
  Body<double, 3> body = test::block(20, 10, 6, l0);
  fix(body, Box<3>{0, 0, 0, 0.5 * l0, 10 * l0, 6 * l0});
  apply_force(body, Box<3>{19.5 * l0, 0, 0, 20 * l0, 0.5 * l0, 0.5 * l0}, {0, -1e4, 0});
  const DesignDomain domain(body, {});
  domain.mark_frozen(body);
  const DesignSymmetry mirror(Symmetry::xyz, domain);
  CHECK(mirror.images(0, 0, 0).size() == 7);
  CHECK(mirror.images(0, 0, 0).back() == LatticeCell{19, 9, 5});
  CHECK(DesignSymmetry(Symmetry::z, domain).images(3, 4, 1) == std::vector<LatticeCell>{{3, 4, 4}});
  const auto unmatched_cells = [&](Symmetry symmetry) {
    Body<double, 3> design = body;
    OptimizeSettings o;
    o.rule.target_mass_ratio = 0.5;
    o.rule.filter_radius = 1.6 * l0;
    o.symmetry = symmetry;
    StaticSettings solver;
    solver.kinematics = Kinematics::small;
    const OptimizeResult r = optimize(design, domain, o, solver);
    CHECK(r.converged);
    std::map<LatticeCell, bool> cells;
    for (std::size_t q = 0; q < design.size(); ++q) cells[cell_of(design, q)] = true;
    std::size_t unmatched = 0;
    for (const auto& [c, present] : cells)
      if (!(design.particles.flags[std::size_t(find_cell(design, c))] &
            ParticleFlags<3>::loaded))  // the load is the asymmetry
        unmatched += !cells.count({c.i, c.j, 5 - c.k});
    MESSAGE("symmetry " << int(symmetry) << ": " << cells.size() << " cells, " << unmatched
                        << " without their image in z, " << r.stop_reason);
    return unmatched;
  };
  CHECK(unmatched_cells(Symmetry::z) == 0);
  CHECK(unmatched_cells(Symmetry::none) > 10);  // the problem itself is not symmetric
}
