#include "engine/io/simulation.h"

#include <mpstopo/version.h>

#include <chrono>
#include <cstdio>
#include <ostream>

#include "engine/io/body_pictures.h"
#include "engine/io/output_folder.h"
#include "engine/io/results_io.h"
#include "engine/io/scene_setup.h"
#include "engine/io/vtk_files.h"
#include "engine/model/force_evaluator.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/frequencies.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {
namespace {

const char* name_of(Kinematics k) { return k == Kinematics::finite ? "finite" : "small"; }

template <class Real>
SimulationOutcome simulate_as(const Scene& scene, const std::filesystem::path& out_dir, std::ostream* log,
                              const std::atomic<bool>* interrupt) {
  const auto start = std::chrono::steady_clock::now();
  Body<Real> body = build_body<Real>(scene);
  const auto probes = select_probes(scene, body);
  const SolverSettings& s = scene.solver;
  // The scene is good: only now is the folder created or cleared.
  prepare_output_folder(out_dir, false);
  nlohmann::json j;
  j["version"] = version;
  j["status"] = "running";
  j["name"] = scene.name;
  j["scene"] = scene.source;
  j["units"] = scene.units == Units::si ? "SI (m, N, Pa)" : "none";
  std::vector<std::string> warnings = scene_warnings(scene, body);
  if (!scene.loads.empty() && !scene.loads.front().load_case.empty())
    warnings.push_back(scene.source +
                       ": [[load]] case: the analysis applies the loads of every case together "
                       "(only `mpstopo optimize` solves the cases one at a time)");
  j["warnings"] = warnings;
  write_json(out_dir / "summary.json", j);
  if (log)
    for (const std::string& w : warnings) *log << "mpstopo: warning: " << w << '\n';
  j["particles"] = body.size();
  j["bonds"] = body.bonds.count();
  j["kinematics"] = name_of(s.kinematics);
  j["precision"] = std::is_same_v<Real, float> ? "float" : "double";
  j["surface_correction"] =
      scene.lattice.surface_correction == SurfaceCorrection::none ? "none" : "directional";
  if (log)
    *log << "mpstopo: " << scene.name << ": " << body.size() << " particles, " << body.bonds.count()
         << " bonds, " << name_of(s.kinematics) << " kinematics\n";
  SimulationOutcome outcome;
  // A progress line at most once a second (none for a solve that takes less).
  auto last_line = std::chrono::steady_clock::now();
  const auto due = [&] {
    const auto now = std::chrono::steady_clock::now();
    if (!log || now - last_line < std::chrono::seconds(1)) return false;
    last_line = now;
    return true;
  };
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  if (s.analysis == Analysis::static_equilibrium) {
    StaticSettings ss = static_settings(s);
    ss.interrupt = interrupt;
    ss.progress = [&](const SolveProgress& p) {
      if (!due()) return;
      char line[160];
      std::snprintf(line, sizeof line,
                    "mpstopo: static: iteration %lld, residual %.2e of the load (tolerance %.0e)%s, %.0f s\n",
                    p.iterations, p.residual, s.tolerance,
                    p.load_factor < 1
                        ? (", load step at " + std::to_string(int(100 * p.load_factor)) + " %").c_str()
                        : "",
                    elapsed());
      *log << line << std::flush;
    };
    const StaticResult r = solve_static(body, ss);
    outcome.interrupted = r.interrupted;
    // After the solve, so that the power iteration's work columns reuse the solve's freed memory
    // instead of adding to its peak (the body is only read: the order changes no result).
    const double limit = stable_time_step(body);
    j["analysis"] = "static";
    j["method"] = s.method == StaticMethod::newton ? "newton" : "dynamic_relaxation";
    j["stability_limit"] = limit;
    j["time_step"] = s.time_step_factor * limit;
    j["steps"] = r.iterations;
    j["iterations"] = r.iterations;
    j["load_steps"] = r.load_steps;
    j["converged"] = r.converged;
    j["residual"] = r.residual;
    if (r.at_working_precision) j["at_working_precision"] = true;
    j["solve_seconds"] = r.wall_seconds;
    if (!r.converged) j["failure"] = r.failure;
    outcome.valid = r.converged;
    if (log)
      *log << "mpstopo: static " << (r.converged ? "converged" : "did NOT converge") << " in " << r.iterations
           << " iterations, residual " << r.residual << " (tolerance " << s.tolerance << ")"
           << (r.at_working_precision
                   ? ", at the working precision of float (the correction below its resolution)"
                   : "")
           << (r.converged ? "" : ": " + r.failure) << '\n';
  } else {
    DynamicSettings ds = dynamic_settings(s);
    ds.interrupt = interrupt;
    const auto dynamic_start = std::chrono::steady_clock::now();
    ds.progress = [&](double t, long long steps) {
      if (!due()) return;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - dynamic_start).count();
      char line[160];
      std::snprintf(line, sizeof line,
                    "mpstopo: dynamic: t = %.4g of %.4g s, %lld steps, %.0f steps/s, %.0f s\n", t, s.end_time,
                    steps, wall > 0 ? double(steps) / wall : 0.0, elapsed());
      *log << line << std::flush;
    };
    const DynamicResult r = solve_dynamic(body, ds, probes);
    outcome.interrupted = r.interrupted;
    j["analysis"] = "dynamic";
    j["time_step"] = r.time_step;
    j["stability_limit"] = r.stability_limit;
    j["highest_frequency"] = r.highest_frequency;
    if (s.damping > 0) {
      j["lowest_frequency"] = r.lowest_frequency;
      j["damping_coefficient"] = r.damping_coefficient;
    }
    j["steps"] = r.steps;
    j["end_time"] = r.history.time.empty() ? 0.0 : r.history.time.back();
    j["finished"] = r.finished;
    j["solve_seconds"] = r.wall_seconds;
    if (!r.finished) j["failure"] = r.failure;
    outcome.valid = r.finished;
    write_probes_csv(out_dir / "probes.csv", probes, r.history);
    if (log)
      *log << "mpstopo: dynamic " << (r.finished ? "finished" : "FAILED") << ": " << r.steps << " steps of "
           << r.time_step << " s" << (r.finished ? "" : ": " + r.failure) << '\n';
  }
  evaluate_von_mises(body, s.kinematics);
  nlohmann::json probe_json = nlohmann::json::object();
  for (const auto& probe : probes) {
    const auto d = probe_displacement(body, probe);
    probe_json[probe.name] = {{"displacement", {d[0], d[1]}}, {"particles", probe.particles.size()}};
  }
  j["probes"] = probe_json;
  double vm_max = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    vm_max = std::max(vm_max, double(body.particles.von_mises[q]));
  j["max_von_mises"] = vm_max;
  const auto files_start = std::chrono::steady_clock::now();
  write_particles_csv(out_dir / "particles.csv", body);
  write_vtu(out_dir / "state.vtu", body);
  write_deformed_picture(out_dir / "von_mises.png", body, scene, scene_marks(scene, body),
                         "von Mises stress, deformed");
  j["status"] = outcome.interrupted ? "interrupted" : "finished";
  j["valid"] = outcome.valid;
  j["wall_seconds"] = elapsed();
  // Where the time went, s: the solve, the files, and the rest (the body and its checks, the
  // stability limit).
  const double solve_seconds = j.value("solve_seconds", 0.0);
  const double files_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - files_start).count();
  j["phase_seconds"] = {{"solve", solve_seconds},
                        {"files", files_seconds},
                        {"other", elapsed() - solve_seconds - files_seconds}};
  write_json(out_dir / "summary.json", j);
  outcome.summary = std::move(j);
  return outcome;
}

}  // namespace

SimulationOutcome simulate(const Scene& scene, const std::filesystem::path& out_dir, std::ostream* log,
                           const std::atomic<bool>* interrupt) {
  return scene.solver.precision == Precision::single_precision
             ? simulate_as<float>(scene, out_dir, log, interrupt)
             : simulate_as<double>(scene, out_dir, log, interrupt);
}

}  // namespace mpstopo
