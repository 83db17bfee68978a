#include "engine/io/simulation.h"

#include <chrono>
#include <cstdio>
#include <optional>
#include <ostream>

#include "engine/io/body_pictures.h"
#include "engine/io/output_folder.h"
#include "engine/io/results_io.h"
#include "engine/io/run_summary.h"
#include "engine/io/scene_keys.h"
#include "engine/io/scene_setup.h"
#include "engine/io/static_backend.h"
#include "engine/io/vtk_files.h"
#include "engine/model/cell_neighbours.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {
namespace {

using Clock = std::chrono::steady_clock;

// True at most once a second, and never without a log: a progress line for a solve that takes
// longer than that.
class ProgressThrottle {
 public:
  explicit ProgressThrottle(std::ostream* log) : log_(log), last_(Clock::now()) {}
  bool due() {
    const auto now = Clock::now();
    if (!log_ || now - last_ < std::chrono::seconds(1)) return false;
    last_ = now;
    return true;
  }

 private:
  std::ostream* log_;
  Clock::time_point last_;
};

// The run's pictures: the deformed body coloured by von Mises (von_mises.png); in 3D the rendered
// view, and beside it the three sections through the middle at the same magnification.
template <class Real>
void write_state_pictures(const std::filesystem::path& dir, const Body<Real, 2>& body, const Scene& scene) {
  write_deformed_picture(dir / "von_mises.png", body, scene, scene_marks(scene, body),
                         "von Mises stress, deformed");
}
template <class Real>
void write_state_pictures(const std::filesystem::path& dir, const Body<Real, 3>& body, const Scene& scene) {
  const double m = write_solid_picture(dir / "von_mises.png", body, scene, "von Mises stress, deformed");
  for (int normal = 0; normal < 3; ++normal)
    write_section_picture(dir / (std::string("section_") + "xyz"[normal] + ".png"), body, scene, normal,
                          "von Mises stress, deformed", m);
}

// One `mpstopo simulate` run, step by step: prepare, announce, solve, write, summarise.
template <class Real, int Dimension>
class Simulation {
 public:
  Simulation(const Scene& scene, const std::filesystem::path& out_dir, std::ostream* log,
             const std::atomic<bool>* interrupt, StaticBackend* backend)
      : scene_(scene),
        out_dir_(out_dir),
        writes_(!backend || backend->writes_files()),
        log_(writes_ ? log : nullptr),
        interrupt_(interrupt),
        backend_(backend),
        start_(Clock::now()),
        throttle_(log),
        body_(writes_
                  ? build_body<Real, Dimension>(scene, backend ? BodyBonds::none : BodyBonds::built)
                  : Body<Real, Dimension>(scene.material, scene.lattice.spacing,
                                          scene.lattice.influence_radius, scene.lattice.surface_correction)) {
  }

  // The body's probes and warnings; then (the scene is good) the folder and a summary that says
  // "running".
  void prepare() {
    // The whole body's checks, where it is built (another rank of a backend builds its part below).
    if (writes_) {
      probes_ = select_probes(scene_, body_);
      warnings_ = scene_warnings(scene_, body_);
    }
    if (has_load_cases(scene_))
      warnings_.push_back(scene_.source +
                          ": [[load]] case: the analysis applies the loads of every case together "
                          "(only `mpstopo optimize` solves the cases one at a time)");
    if (backend_ && scene_.solver.analysis != Analysis::static_equilibrium)
      throw InputError(scene_.source + ": [solver] analysis = \"dynamic\": the " + backend_->name() +
                       " backend solves static analyses only (run a dynamic one without --backend)");
    summary_ = summary_head(scene_, "running", warnings_);
    summary_["backend"] = backend_ ? backend_->name() : "engine";
    summary_["ranks"] = backend_ ? backend_->ranks() : 1;
    // Every rank has checked the scene: a rank that refused it (a file only it cannot read, a
    // machine of its own with less memory) stops the others here, before a folder is made.
    if (backend_ && backend_->first_refusing_rank(true) >= 0)
      throw InputError(scene_.source + ": rank " + std::to_string(backend_->refusing_rank()) +
                       " refused the scene (its message says why)");
    if (backend_) build_parts();
    if (writes_) {
      prepare_output_folder(out_dir_, false);
      write_json(out_dir_ / "summary.json", summary_);
    }
    // Every rank writes its piece of the state into the folder: none goes on before it exists
    // (a solve refused at once has no collective that would hold them back).
    if (backend_) backend_->barrier();
  }

  void announce() {
    if (!writes_) return;  // the summary's and the log's, of the whole body
    log_warnings(log_, warnings_);
    summary_["dimension"] = Dimension;
    // A backend's body has no bond table: its bonds are counted from its cells.
    const std::size_t bonds =
        backend_ ? CellNeighbours<Body<Real, Dimension>>(body_).bond_count() : body_.bonds.count();
    summary_["particles"] = body_.size();
    summary_["bonds"] = bonds;
    summary_["kinematics"] = word_of(scene_.solver.kinematics());
    summary_["precision"] = word_of(scene_.solver.precision);
    summary_["surface_correction"] = word_of(scene_.lattice.surface_correction);
    if (log_)
      *log_ << "mpstopo: " << scene_.name << ": " << body_.size() << " particles, " << bonds << " bonds, "
            << word_of(scene_.solver.kinematics()) << " kinematics\n";
  }

  void solve() {
    if (scene_.solver.analysis == Analysis::static_equilibrium)
      solve_statics();
    else
      solve_dynamics();
  }

  // The state's stresses, then particles.csv, state.vtu and the pictures. Across ranks, every
  // rank writes its piece of the state (state_NNNN.vtu, its owned cells) and, once all are
  // written, rank 0 the parallel state.pvtu that names them and the other files.
  void write() {
    const bool pieces = backend_ && backend_->ranks() > 1;
    if (!writes_ && !pieces) return;
    // A backend's solve leaves the von Mises stress in the body (which has no bonds to find it).
    if (!backend_) evaluate_von_mises(body_, scene_.solver.kinematics());
    const auto files_start = Clock::now();
    if (pieces) {
      write_vtu_piece(out_dir_ / piece_name(backend_->rank()), body_, backend_->owned_cells());
      backend_->barrier();
      if (!writes_) return;
      std::vector<std::string> names;
      for (int r = 0; r < backend_->ranks(); ++r) names.push_back(piece_name(r));
      write_pvtu<Dimension>(out_dir_ / "state.pvtu", names);
    } else {
      write_vtu(out_dir_ / "state.vtu", body_);
    }
    write_particles_csv(out_dir_ / "particles.csv", body_);
    write_state_pictures(out_dir_, body_, scene_);
    files_seconds_ = seconds_since(files_start);
  }

  static std::string piece_name(int rank) {
    char name[32];
    std::snprintf(name, sizeof name, "state_%04d.vtu", rank);
    return name;
  }

  SimulationOutcome summarise() {
    // Another rank of a backend holds its own particles only, and writes no summary.
    if (!writes_) return std::move(outcome_);
    summary_["probes"] = probes_summary(body_, probes_);
    double vm_max = 0;
    for (std::size_t q = 0; q < body_.size(); ++q)
      vm_max = std::max(vm_max, double(body_.particles.von_mises[q]));
    summary_["max_von_mises"] = vm_max;
    summary_["status"] = outcome_.interrupted ? "interrupted" : "finished";
    summary_["valid"] = outcome_.valid;
    summary_["wall_seconds"] = seconds_since(start_);
    // Where the time went, s: the solve, the files, and the rest (the body and its checks, the
    // stability limit).
    const double solve_seconds = summary_.value("solve_seconds", 0.0);
    summary_["phase_seconds"] = {{"solve", solve_seconds},
                                 {"files", files_seconds_},
                                 {"other", seconds_since(start_) - solve_seconds - files_seconds_}};
    write_json(out_dir_ / "summary.json", summary_);
    outcome_.summary = std::move(summary_);
    return std::move(outcome_);
  }

 private:
  // The ranks' parts: the whole body's bounds and load counts from the rank that built it, the
  // backend's partition of those cells, and every other rank's part with its halo.
  void build_parts() {
    std::vector<double> facts;
    if (writes_) {
      LatticeCell lo, hi;
      cell_bounds(body_, lo, hi);
      facts = {double(lo.i), double(lo.j), double(lo.k), double(hi.i), double(hi.j), double(hi.k)};
      for (const std::size_t n : load_counts(scene_, body_)) facts.push_back(double(n));
    }
    backend_->broadcast(facts);
    const LatticeCell lo{int(facts[0]), int(facts[1]), int(facts[2])},
        hi{int(facts[3]), int(facts[4]), int(facts[5])};
    LatticeCell part_lo, part_hi;
    backend_->partition(Dimension, body_.stencil().reach(), lo, hi, part_lo, part_hi);
    if (writes_) return;
    const std::vector<std::size_t> counts(facts.begin() + 6, facts.end());
    body_ = build_body_part<Real, Dimension>(scene_, part_lo, part_hi, counts);
  }

  void solve_statics() {
    StaticSettings settings = scene_.solver.statics;
    settings.interrupt = interrupt_;
    settings.progress = [&](const SolveProgress& p) {
      if (!throttle_.due()) return;
      char line[160];
      std::snprintf(line, sizeof line,
                    "mpstopo: static: iteration %lld, residual %.2e of the load (tolerance %.0e)%s, %.0f s\n",
                    p.iterations, p.residual, settings.tolerance,
                    p.load_factor < 1
                        ? (", load step at " + std::to_string(int(100 * p.load_factor)) + " %").c_str()
                        : "",
                    seconds_since(start_));
      *log_ << line << std::flush;
    };
    const StaticResult r = backend_ ? backend_->solve(body_, settings) : solve_static(body_, settings);
    outcome_.interrupted = r.interrupted;
    outcome_.valid = r.converged;
    nlohmann::json& j = summary_;
    // After the solve, so that the power iteration's work columns reuse the solve's freed memory
    // instead of adding to its peak (the body is only read: the order changes no result). A
    // backend estimates it across its ranks in its solve() call, and not for a solve it refused.
    if (writes_) {
      const std::optional<double> limit = backend_ ? backend_->stability_limit() : stable_time_step(body_);
      if (limit) {
        j["stability_limit"] = *limit;
        j["time_step"] = settings.time_step_factor * *limit;
      }
    }
    j["analysis"] = "static";
    j["method"] = word_of(settings.method);
    j["steps"] = r.iterations;
    j["iterations"] = r.iterations;
    j["load_steps"] = r.load_steps;
    j["converged"] = r.converged;
    j["residual"] = r.residual;
    if (r.at_working_precision) j["at_working_precision"] = true;
    j["solve_seconds"] = r.wall_seconds;
    if (!r.converged) j["failure"] = r.failure;
    if (log_)
      *log_ << "mpstopo: static " << (r.converged ? "converged" : "did NOT converge") << " in "
            << r.iterations << " iterations, residual " << r.residual << " (tolerance " << settings.tolerance
            << ")"
            << (r.at_working_precision
                    ? ", at the working precision of float (the correction below its resolution)"
                    : "")
            << (r.converged ? "" : ": " + r.failure) << '\n';
  }

  void solve_dynamics() {
    DynamicSettings settings = scene_.solver.dynamics;
    settings.interrupt = interrupt_;
    const auto dynamic_start = Clock::now();
    settings.progress = [&](double t, long long steps) {
      if (!throttle_.due()) return;
      const double wall = seconds_since(dynamic_start);
      char line[160];
      std::snprintf(line, sizeof line,
                    "mpstopo: dynamic: t = %.4g of %.4g s, %lld steps, %.0f steps/s, %.0f s\n", t,
                    settings.end_time, steps, wall > 0 ? double(steps) / wall : 0.0, seconds_since(start_));
      *log_ << line << std::flush;
    };
    const DynamicResult r = solve_dynamic(body_, settings, probes_);
    outcome_.interrupted = r.interrupted;
    outcome_.valid = r.finished;
    nlohmann::json& j = summary_;
    j["analysis"] = "dynamic";
    j["time_step"] = r.time_step;
    j["stability_limit"] = r.stability_limit;
    j["highest_frequency"] = r.highest_frequency;
    if (settings.damping_ratio > 0) {
      j["lowest_frequency"] = r.lowest_frequency;
      j["damping_coefficient"] = r.damping_coefficient;
    }
    j["steps"] = r.steps;
    j["end_time"] = r.history.time.empty() ? 0.0 : r.history.time.back();
    j["finished"] = r.finished;
    j["solve_seconds"] = r.wall_seconds;
    if (!r.finished) j["failure"] = r.failure;
    write_probes_csv(out_dir_ / "probes.csv", probes_, r.history);
    if (log_)
      *log_ << "mpstopo: dynamic " << (r.finished ? "finished" : "FAILED") << ": " << r.steps << " steps of "
            << r.time_step << " s" << (r.finished ? "" : ": " + r.failure) << '\n';
  }

  const Scene& scene_;
  const std::filesystem::path out_dir_;
  const bool writes_;  // this process writes the files and the progress lines
  std::ostream* log_;
  const std::atomic<bool>* interrupt_;
  StaticBackend* backend_;
  const Clock::time_point start_;
  ProgressThrottle throttle_;
  // The square lattice's or the cubic lattice's: every step is the same code for both, through
  // the overloads of the two bodies.
  Body<Real, Dimension> body_;
  std::vector<ProbeSelection> probes_;
  std::vector<std::string> warnings_;
  nlohmann::json summary_;
  SimulationOutcome outcome_;
  double files_seconds_ = 0;
};

}  // namespace

SimulationOutcome simulate(const Scene& scene, const std::filesystem::path& out_dir, std::ostream* log,
                           const std::atomic<bool>* interrupt, StaticBackend* backend) {
  const auto run = [&](auto simulation) {
    simulation.prepare();
    simulation.announce();
    simulation.solve();
    simulation.write();
    return simulation.summarise();
  };
  return with_precision(scene, [&](auto real) {
    using Real = decltype(real);
    if (scene.lattice.dimension == 3)
      return run(Simulation<Real, 3>(scene, out_dir, log, interrupt, backend));
    return run(Simulation<Real, 2>(scene, out_dir, log, interrupt, backend));
  });
}

}  // namespace mpstopo
