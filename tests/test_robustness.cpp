// Nothing lost, nothing hangs (issue 9), at the level of the library: solves that give up or stop
// when told and say why, checkpoints that resume an optimisation to the bit, output files that are
// whole or absent, and designs of hard scenes that reach the target in one piece.
#include <doctest/doctest.h>
#include <png.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/io/checkpoint.h"
#include "engine/io/output_file.h"
#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/model/connectivity.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/krylov.h"
#include "engine/solve/static_solver.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

// A folder of this process's own, removed at the end of the test.
struct TemporaryFolder {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("mpstopo_test_robustness_" + std::to_string(::getpid()));
  TemporaryFolder() { std::filesystem::create_directories(path); }
  ~TemporaryFolder() { std::filesystem::remove_all(path); }
};

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The scene's full domain as run_optimization prepares it.
struct Prepared {
  Scene scene;
  Body<double, 2> body;
  DesignDomain domain;
  StaticSettings solver;
  explicit Prepared(const std::string& file)
      : scene(load_scene(file)),
        body(build_body<double>(scene)),
        domain(body, optimize_settings_of(scene).frozen),
        solver(scene.solver.statics) {
    domain.mark_frozen(body);
  }
};

// Every column of two bodies, byte for byte.
bool same_columns(Body<double, 2>& a, Body<double, 2>& b) {
  std::vector<std::string> ca, cb;
  const auto bytes = [](std::vector<std::string>& out) {
    return [&out](const auto& column) {
      out.emplace_back(reinterpret_cast<const char*>(column.data()), column.size() * sizeof(column[0]));
    };
  };
  a.particles.for_each_column(bytes(ca));
  b.particles.for_each_column(bytes(cb));
  return ca == cb;
}

const std::string hard = std::string(MPSTOPO_SOURCE_DIR) + "/scenes/hard/";

// Why read_checkpoint refuses `checkpoint` for `scene` and a body of it, or "accepted".
template <class Real>
std::string refusal(const std::filesystem::path& checkpoint, const Scene& scene, Body<Real, 2> body) {
  OptimizerState<Real> state;
  try {
    read_checkpoint(checkpoint, scene, body, state);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE("GMRES gives up after a restart cycle without progress") {
  // The cyclic shift: GMRES restarted every 10 of its 100 dimensions makes no progress at all
  // on b = e_1 (the Krylov space of e_1 holds no part of the solution e_100 until step 100).
  constexpr int n = 100;
  const LinearOperator shift = [](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    out.resize(n);
    for (int k = 0; k < n; ++k) out[(k + 1) % n] = v[k];
  };
  const LinearOperator identity = [](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = v; };
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n), x;
  b[0] = 1;
  KrylovSettings s;
  s.restart = 10;
  s.max_iterations = 100000;
  s.relative_tolerance = 1e-8;
  const KrylovResult r = gmres(shift, identity, b, x, s);
  CHECK(!r.converged);
  CHECK(r.stagnated);
  CHECK(r.iterations == 10);  // one cycle, not max_iterations
  CHECK(r.relative_residual == doctest::Approx(1.0));
}

TEST_CASE("a Krylov solve ends when told to, and says so") {
  int calls = 0;
  const LinearOperator identity = [](const Eigen::VectorXd& v, Eigen::VectorXd& out) { out = v; };
  const LinearOperator laplacian = [](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    out = 2 * v;
    for (int k = 0; k + 1 < v.size(); ++k) out[k] -= v[k + 1], out[k + 1] -= v[k];
  };
  Eigen::VectorXd b = Eigen::VectorXd::Ones(400), x;
  KrylovSettings s;
  s.relative_tolerance = 1e-12;
  s.max_iterations = 100000;
  s.stop = [&calls] { return ++calls > 5; };
  const KrylovResult cg = conjugate_gradients(laplacian, identity, b, x, s);
  CHECK(cg.stopped);
  CHECK(!cg.converged);
  CHECK(cg.iterations == 5);
  calls = 0;
  const KrylovResult gm = gmres(laplacian, identity, b, x, s);
  CHECK(gm.stopped);
  CHECK(gm.iterations == 5);
}

namespace {

// A cantilever at Poisson's ratio 0.49999, l0 = 0.01 m, clamped over x < 0 (two columns) and loaded
// down by 1e5 N over its last column.
Body<double, 2> nearly_incompressible_cantilever(double length, double depth) {
  Material m = test::steel_like();
  m.poisson_ratio = 0.49999;
  Body<double, 2> body(m, 0.01, 2.0, SurfaceCorrection::directional);
  body.fill({{-0.02, 0, length, depth}});
  body.rebuild_bonds();
  fix(body, {-0.02, 0, 0, depth});
  apply_force(body, {length - 0.01, 0, length, depth}, {0.0, -1e5});
  return body;
}

}  // namespace

TEST_CASE("a nearly incompressible body (Poisson's ratio 0.49999) converges in the default settings") {
  // Before, GMRES under the two-level preconditioner of the linear stiffness stalled at 0.99 of
  // the residual for 400 iterations a step, and the load stepping tried again and again.
  for (const Kinematics k : {Kinematics::finite, Kinematics::small}) {
    CAPTURE(int(k));
    Body<double, 2> body = nearly_incompressible_cantilever(0.6, 0.06);
    StaticSettings s;
    s.kinematics = k;
    const StaticResult r = solve_static(body, s);
    CHECK(r.converged);
    CHECK(r.residual <= 1e-6);
    CHECK(r.iterations <= 10);
  }
}

TEST_CASE("a static solve stops at its wall-clock bound and at the interrupt flag, naming which") {
  test::Cantilever beam = test::cantilever(1.0, 0.1, 10, -1e5);
  StaticSettings s;
  s.max_seconds = 1e-9;
  StaticResult r = solve_static(beam.body, s);
  CHECK(!r.converged);
  CHECK(!r.interrupted);
  CHECK(r.failure.find("reached max_seconds") == 0);
  std::atomic<bool> stop{true};
  s.max_seconds = 3600;
  s.interrupt = &stop;
  s.method = StaticMethod::dynamic_relaxation;
  r = solve_static(beam.body, s);
  CHECK(!r.converged);
  CHECK(r.interrupted);
  CHECK(r.failure == "interrupted");
}

TEST_CASE("an output file is replaced whole or not at all") {
  TemporaryFolder dir;
  const auto file = dir.path / "data.txt";
  write_file(file, "old contents\n");
  {
    OutputFile out(file);
    out.stream() << "new, but never committed";
    CHECK(std::filesystem::exists(temporary_name(file)));
  }  // as a run killed mid-write would leave it, but for the temporary file
  CHECK(read(file) == "old contents\n");
  CHECK(!std::filesystem::exists(temporary_name(file)));
  {
    OutputFile out(file);
    for (int k = 0; k < 100000; ++k) out.stream() << k << '\n';  // beyond the buffer
    CHECK(read(file) == "old contents\n");                       // until committed
    out.commit();
  }
  const std::string now = read(file);
  CHECK(now.substr(0, 4) == "0\n1\n");
  CHECK(now.substr(now.size() - 6) == "99999\n");
  CHECK_THROWS_AS(write_file(dir.path / "no_such_folder" / "x", "x"), EnvironmentError);
}

TEST_CASE("a checkpoint resumes an optimisation to the same design, bit for bit") {
  TemporaryFolder dir;
  const std::string file = hard + "corner_load.toml";
  Prepared whole(file);
  const OptimizeResult reference = optimize(whole.body, whole.domain, *whole.scene.optimize, whole.solver);
  REQUIRE(reference.history.size() > 12);

  for (const int stop_after : {1, 7, 12}) {
    CAPTURE(stop_after);
    Prepared first(file);
    {
      Optimizer<double> run(first.body, first.domain, *first.scene.optimize, first.solver);
      for (int k = 0; k < stop_after; ++k) run.apply(run.plan());
      write_checkpoint(dir.path / checkpoint_file_name, first.scene, first.body, run.state());
    }  // the run ends here, as a killed process's would
    Prepared second(file);
    OptimizerState<double> state;
    read_checkpoint(dir.path / checkpoint_file_name, second.scene, second.body, state);
    CHECK(state.stage == stop_after);
    Optimizer<double> resumed(second.body, second.domain, *second.scene.optimize, second.solver, state);
    while (!resumed.finished()) resumed.apply(resumed.plan());
    const OptimizeResult& r = resumed.result();
    CHECK(r.stop == reference.stop);
    CHECK(r.stop_reason == reference.stop_reason);
    REQUIRE(r.history.size() == reference.history.size());
    for (std::size_t k = 0; k < r.history.size(); ++k) {
      CHECK(r.history[k].mass_ratio == reference.history[k].mass_ratio);
      CHECK(r.history[k].compliance == reference.history[k].compliance);
      CHECK(r.history[k].stress.std == reference.history[k].stress.std);
    }
    CHECK(same_columns(second.body, whole.body));
  }
}

// Finite kinematics, symmetry and a domain drawn as a picture each carry state of their own into
// a stage (the Newton warm start at large displacement, the mirrored design, the picture's frozen
// cells): the resumed run must still be the uninterrupted one, bit for bit.
TEST_CASE(
    "a checkpoint resumes to the same design under finite kinematics and symmetry and a picture domain" *
    doctest::test_suite("slow")) {
  TemporaryFolder dir;
  const std::string scenes = std::string(MPSTOPO_SOURCE_DIR) + "/scenes/";
  for (const std::string& file :
       {hard + "holes_finite.toml", scenes + "bridge_symmetric.toml", scenes + "domain_picture.toml"}) {
    CAPTURE(file);
    Prepared whole(file);
    const OptimizeResult reference = optimize(whole.body, whole.domain, *whole.scene.optimize, whole.solver);
    REQUIRE(reference.history.size() > 10);
    Prepared first(file);
    {
      Optimizer<double> run(first.body, first.domain, *first.scene.optimize, first.solver);
      for (int k = 0; k < 9; ++k) run.apply(run.plan());
      write_checkpoint(dir.path / checkpoint_file_name, first.scene, first.body, run.state());
    }
    Prepared second(file);
    OptimizerState<double> state;
    read_checkpoint(dir.path / checkpoint_file_name, second.scene, second.body, state);
    Optimizer<double> resumed(second.body, second.domain, *second.scene.optimize, second.solver, state);
    while (!resumed.finished()) resumed.apply(resumed.plan());
    const OptimizeResult& r = resumed.result();
    CHECK(r.stop == reference.stop);
    REQUIRE(r.history.size() == reference.history.size());
    for (std::size_t k = 0; k < r.history.size(); ++k) {
      CHECK(r.history[k].mass_ratio == reference.history[k].mass_ratio);
      CHECK(r.history[k].compliance == reference.history[k].compliance);
    }
    CHECK(r.design.stage == reference.design.stage);
    CHECK(same_columns(second.body, whole.body));
  }
}

TEST_CASE("a checkpoint of another scene, precision or a damaged one is refused, naming the file") {
  TemporaryFolder dir;
  const std::string file = hard + "corner_load.toml";
  Prepared p(file);
  Optimizer<double> run(p.body, p.domain, *p.scene.optimize, p.solver);
  run.apply(run.plan());
  const auto checkpoint = dir.path / checkpoint_file_name;
  write_checkpoint(checkpoint, p.scene, p.body, run.state());
  Scene edited = p.scene;
  edited.fingerprint ^= 1;  // any edit of the text changes it
  CHECK(refusal(checkpoint, edited, build_body<double>(p.scene)).find("a checkpoint of another scene") !=
        std::string::npos);
  CHECK(refusal(checkpoint, p.scene, build_body<float>(p.scene)).find("another [solver] precision") !=
        std::string::npos);
  const std::string bytes = read(checkpoint);
  write_file(checkpoint, bytes.substr(0, bytes.size() / 2));
  CHECK(refusal(checkpoint, p.scene, build_body<double>(p.scene)).find("checksum does not match") !=
        std::string::npos);
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  write_file(checkpoint, flipped);
  CHECK(refusal(checkpoint, p.scene, build_body<double>(p.scene)).find("checksum does not match") !=
        std::string::npos);
  write_file(checkpoint, "something else");
  const std::string other = refusal(checkpoint, p.scene, build_body<double>(p.scene));
  CHECK(other.find(checkpoint.string() + ": not an mpstopo checkpoint") == 0);
}

TEST_CASE("a checkpoint of a scene whose domain picture has changed is refused, naming the picture") {
  TemporaryFolder dir;
  // A 24 x 8 picture of material, clamped on the left, loaded at the right end.
  const auto draw = [&](bool hole) {
    std::vector<png_byte> rgb(24 * 8 * 3, 20);
    if (hole)
      for (int k = 0; k < 3; ++k) rgb[std::size_t((3 * 24 + 12) * 3 + k)] = 255;  // one pixel white
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = 24, image.height = 8, image.format = PNG_FORMAT_RGB;
    REQUIRE(png_image_write_to_file(&image, (dir.path / "domain.png").c_str(), 0, rgb.data(), 0, nullptr));
  };
  draw(false);
  std::ofstream(dir.path / "scene.toml") << R"(units = "none"
[material]
young_modulus = 1.0
poisson_ratio = 0.3
density = 1.0
[lattice]
spacing = 1.0
[domain]
image = "domain.png"
[[support]]
box = [0.0, 0.0, 1.0, 8.0]
[[load]]
box = [23.0, 3.0, 24.0, 5.0]
force = [0.0, -1.0]
[solver]
kinematics = "small"
[optimize]
target_mass_ratio = 0.6
)";
  const std::string scene_file = (dir.path / "scene.toml").string();
  Prepared p(scene_file);
  Optimizer<double> run(p.body, p.domain, *p.scene.optimize, p.solver);
  run.apply(run.plan());
  const auto checkpoint = dir.path / checkpoint_file_name;
  write_checkpoint(checkpoint, p.scene, p.body, run.state());
  const auto refused = [&](const Scene& scene) {
    return refusal(checkpoint, scene, build_body<double>(scene));
  };
  CHECK(refused(load_scene(scene_file)) == "accepted");
  draw(true);
  const std::string why = refused(load_scene(scene_file));
  CHECK(why.find((dir.path / "domain.png").string() + " (it has changed since the run began)") !=
        std::string::npos);
}

TEST_CASE("a frozen block that is an island is reported as not connected") {
  // A support column, a bar to x = 10, and a frozen block at x 12..15 beyond a gap of one cell
  // that bonds of reach 3 l0 bridge but the material does not.
  Body<double, 2> body =
      test::rectangle(16, 4, 0.01, SurfaceCorrection::directional, PlaneModel::strain, 3.0);
  std::vector<bool> keep(body.size(), true);
  for (std::size_t p = 0; p < body.size(); ++p) {
    const int i = body.particles.i[p];
    if (i == 0) body.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
    if (i >= 12) body.particles.flags[p] |= frozen;
    keep[p] = i != 11;
  }
  body.particles.compact(keep);
  body.rebuild_bonds();
  const auto by_bonds = connected_to_supports(body);
  CHECK(std::all_of(by_bonds.begin(), by_bonds.end(), [](bool b) { return b; }));
  const DesignConnectivity c = design_connectivity(body);
  CHECK(!c.connected);
  CHECK(c.apart == 16);
  CHECK(c.frozen_apart == 16);
  CHECK(c.why.find("16 particles (16 frozen, 0 loaded)") == 0);
  Body<double, 2> whole = test::rectangle(16, 4, 0.01);
  for (std::size_t p = 0; p < whole.size(); ++p)
    if (whole.particles.i[p] == 0) whole.particles.flags[p] = fixed_x | fixed_y | fixed_rotation;
  CHECK(design_connectivity(whole).connected);
}

TEST_CASE("hard scenes reach the target mass in one connected piece with every solve converged" *
          doctest::test_suite("slow")) {
  // Issue 9's cases (a loaded column left on a hinge, a frozen tip cut off, a frozen block left
  // floating beside a hole) and harder ones: a corner load, several loads on an edge, holes with
  // frozen material under finite kinematics.
  for (const std::string name : {"cantilever_small_half", "cantilever_frozen_tip", "hole_frozen",
                                 "corner_load", "edge_loads", "holes_finite"}) {
    CAPTURE(name);
    Prepared p(hard + name + ".toml");
    const OptimizeSettings& settings = *p.scene.optimize;
    const OptimizeResult r = optimize(p.body, p.domain, settings, p.solver);
    CHECK(r.converged);
    // Stop at the target: settled, a design met there before (the rule cycles), or no design
    // better than the best for a while.
    CHECK((r.stop == StopReason::settled || r.stop == StopReason::repeated ||
           r.stop == StopReason::no_better_design));
    CHECK(std::abs(r.design.mass_ratio - settings.rule.target_mass_ratio) <= 0.01);
    const DesignConnectivity c = design_connectivity(p.body);
    CHECK_MESSAGE(c.connected, c.why);
    std::size_t frozen_left = 0;
    for (std::size_t q = 0; q < p.body.size(); ++q) frozen_left += (p.body.particles.flags[q] & frozen) != 0;
    Prepared full(hard + name + ".toml");
    std::size_t frozen_full = 0;
    for (std::size_t q = 0; q < full.body.size(); ++q)
      frozen_full += (full.body.particles.flags[q] & frozen) != 0;
    CHECK(frozen_left == frozen_full);  // no frozen or loaded particle was lost
  }
}

TEST_CASE("a Krylov step that stalls falls back to the factorisation, and the result counts it") {
  // Above the automatic direct limit (3 660 unknowns), so GMRES under the multilevel
  // preconditioner; at Poisson's ratio 0.49999 it stalls near the whole residual, and the step
  // falls back to the assembled tangent (measured: two fallbacks, then direct, 3 Newton
  // iterations). A count that is not carried to the result reads 0.
  Body<double, 2> body = nearly_incompressible_cantilever(1.2, 0.1);
  StaticSettings s;
  s.kinematics = Kinematics::finite;
  const StaticResult r = solve_static(body, s);
  CHECK(r.converged);
  CHECK(r.direct_fallbacks >= 1);
  CHECK(r.iterations <= 10);
}
