#include "engine/io/optimization_run.h"

#include <mpstopo/version.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <ostream>

#include "engine/io/animation.h"
#include "engine/io/body_pictures.h"
#include "engine/io/checkpoint.h"
#include "engine/io/design_files.h"
#include "engine/io/output_file.h"
#include "engine/io/output_folder.h"
#include "engine/io/picture.h"
#include "engine/io/plot.h"
#include "engine/io/results_io.h"
#include "engine/io/scene_setup.h"
#include "engine/io/vtk_files.h"
#include "engine/model/connectivity.h"
#include "engine/model/force_evaluator.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/optimizer.h"
#include "engine/optimize/stress_filter.h"

namespace mpstopo {
namespace {

std::string stage_name(const char* prefix, int stage, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%04d%s", prefix, stage, suffix);
  return buf;
}

// With several load cases, compliance is the largest of theirs, and a column a case follows.
void write_history(const std::filesystem::path& file, const std::vector<StageRecord>& history,
                   const std::vector<LoadCase>& cases) {
  OutputFile out(file);
  std::ostream& h = out.stream();
  h << "stage,mass_ratio,mean_von_mises,std_von_mises,relative_std,removed,born,ca_radius,solve_iterations,"
       "residual,wall_seconds,compliance";
  for (const LoadCase& c : cases) h << ",compliance_" << c.name;
  h << '\n';
  h.precision(10);
  for (const StageRecord& r : history) {
    h << r.stage << ',' << r.mass_ratio << ',' << r.stress.mean << ',' << r.stress.std << ','
      << r.stress.relative_std() << ',' << r.removed << ',' << r.born << ',' << r.ca_radius << ','
      << r.solve_iterations << ',' << r.residual << ',' << r.wall_seconds << ',' << r.compliance;
    for (const double c : r.case_compliance) h << ',' << c;
    h << '\n';
  }
  out.commit();
}

nlohmann::json summary_head(const Scene& scene, const std::string& status) {
  nlohmann::json j;
  j["version"] = version;
  j["status"] = status;
  j["name"] = scene.name;
  j["scene"] = scene.source;
  j["units"] = scene.units == Units::si ? "SI (m, N, Pa)" : "none";
  return j;
}

// The stage files already in the folder of a resumed run, below `stage`: the .pvd lists them.
std::vector<std::pair<double, std::string>> stage_files_before(const std::filesystem::path& dir, int stage) {
  std::vector<std::pair<double, std::string>> series;
  for (int k = 0; k < stage; ++k) {
    const std::string name = stage_name("stage_", k, ".vtu");
    if (std::filesystem::exists(dir / name)) series.push_back({double(k), name});
  }
  return series;
}

template <class Real>
OptimizationOutcome run_as(const Scene& scene, const std::filesystem::path& out_dir,
                           const OptimizationOptions& options, std::ostream* log) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  const Clock::time_point setup_start = Clock::now();
  OptimizeSettings settings = optimize_settings_of(scene);
  Body<Real> body = build_body<Real>(scene);
  settings.load_cases = load_cases(scene, body);
  if (settings.load_cases.size() < 2) settings.load_cases.clear();  // one named case is the body's own loads
  const SceneMarks marks = scene_marks(scene, body);
  if (options.resume && settings.load_cases.size() >= 2)
    throw InputError(scene.source +
                     ": [[load]] case: --resume is not available for a scene with several load "
                     "cases (their equilibria are not in the checkpoint): run it again without --resume");
  const DesignDomain domain(body, settings.frozen);
  domain.mark_frozen(body);
  select_probes(scene, body);  // every probe must select particles of the full domain
  StaticSettings solver = static_settings(scene.solver);
  solver.interrupt = options.interrupt;
  OptimizerState<Real> resumed;
  if (options.resume) read_checkpoint(out_dir / checkpoint_file_name, scene, body, resumed);
  // The scene (and the checkpoint) are good: only now is the folder created or cleared.
  prepare_output_folder(out_dir, options.resume);
  std::vector<std::string> warnings = scene_warnings(scene, body);
  if (const std::size_t odd = DesignSymmetry(settings.symmetry, domain).unmatched_cells())
    warnings.push_back(
        scene.source + ": [optimize] symmetry: " + std::to_string(odd) +
        " cells of the domain have a mirror image outside it: the design is symmetric only where "
        "the domain is");
  if (const double radius = requested_filter_radius(settings.rule, domain, body.spacing());
      radius > 0 && !StressFilter(domain, body.spacing(), radius).active())
    warnings.push_back(
        scene.source + ": [optimize] filter_radius: the design's length scale (" + shortest_text(radius) +
        (settings.rule.filter_radius < 0 ? ", 3/40 of the domain's shorter side" : "") +
        ") is less than 1.5 lattice spacings (" + shortest_text(1.5 * body.spacing()) +
        "): the lattice cannot hold it, and the rule runs without one, as with filter_radius = 0 "
        "(a finer lattice, or a larger filter_radius, gives one)");
  if (log)
    for (const std::string& w : warnings) *log << "mpstopo: warning: " << w << '\n';
  nlohmann::json head = summary_head(scene, "running");
  head["warnings"] = warnings;
  write_json(out_dir / "summary.json", head);
  if (log)
    *log << "mpstopo optimize: " << scene.name << ": " << domain.structural_cells()
         << " design cells, target mass ratio " << settings.rule.target_mass_ratio << ", "
         << (scene.solver.kinematics == Kinematics::finite ? "finite" : "small") << " kinematics"
         << (options.resume ? ", resumed at stage " + std::to_string(resumed.stage) : std::string()) << "\n";
  std::vector<std::pair<double, std::string>> series = options.resume
                                                           ? stage_files_before(out_dir, resumed.stage)
                                                           : std::vector<std::pair<double, std::string>>{};
  std::vector<StageRecord> history = resumed.result.history;
  StageProgress progress(log, options.terminal, options.verbosity, settings.rule.target_mass_ratio);
  double stage_file_seconds = 0;
  const auto observer = [&](const StageRecord& r, const Body<Real>& design) {
    progress.stage(r);
    const Clock::time_point files_start = Clock::now();
    if (options.picture_every > 0 && r.stage % options.picture_every == 0) {
      write_topology_picture(
          out_dir / stage_name("topology_stage_", r.stage, ".png"), design, scene, marks,
          "stage " + std::to_string(r.stage) + ", mass ratio " + std::to_string(r.mass_ratio).substr(0, 5));
      const std::string vtu = stage_name("stage_", r.stage, ".vtu");
      write_vtu(out_dir / vtu, design);
      series.push_back({double(r.stage), vtu});
      write_pvd(out_dir / "stages.pvd", series);
    }
    history.push_back(r);
    write_history(out_dir / "history.csv", history, settings.load_cases);
    stage_file_seconds += seconds_since(files_start);
  };
  std::optional<Optimizer<Real>> run;
  if (options.resume)
    run.emplace(body, domain, settings, solver, resumed, StageObserver<Real>(observer));
  else
    run.emplace(body, domain, settings, solver, StageObserver<Real>(observer));
  const auto interrupted = [&] { return options.interrupt && options.interrupt->load(); };
  const double setup_seconds = seconds_since(setup_start);
  const Clock::time_point stages_start = Clock::now();
  double checkpoint_seconds = 0;
  while (!run->finished() && !interrupted()) {
    run->apply(run->plan());
    // Between stages: what a resumed run goes on from.
    if (!run->finished()) {
      const Clock::time_point checkpoint_start = Clock::now();
      write_checkpoint(out_dir / checkpoint_file_name, scene, body, run->state());
      checkpoint_seconds += seconds_since(checkpoint_start);
    }
  }
  progress.finish();
  const double stages_seconds = seconds_since(stages_start);
  const Clock::time_point final_start = Clock::now();
  OptimizeResult result = run->finished() ? run->result() : run->state().result;
  if (!run->finished()) result.stop = StopReason::interrupted, result.stop_reason = stop_word(result.stop);
  OptimizationOutcome outcome;
  outcome.interrupted = result.stop == StopReason::interrupted;
  if (result.history.empty()) {
    // Interrupted before the first stage was planned: the design is the full domain.
    StagePlan first = run->plan();
    result.history.push_back(first.record);
  }
  // The design the run ends on: the best at the target (OptimizeResult::design), or for a run
  // that did not finish the last stage's.
  if (!run->finished()) result.design = result.history.back();
  const StageRecord& last = result.design;
  // The final design in the series at its stage, unless a stage file holds it already: the best
  // design's stage is an earlier one than the last, and the series stays in stage order
  // (ParaView's time).
  const auto at_stage = [&](const std::pair<double, std::string>& e) {
    return e.first == double(last.stage);
  };
  if (std::none_of(series.begin(), series.end(), at_stage)) {
    const std::string vtu = stage_name("stage_", last.stage, ".vtu");
    write_vtu(out_dir / vtu, body);
    const std::pair<double, std::string> entry{double(last.stage), vtu};
    series.insert(std::upper_bound(series.begin(), series.end(), entry), entry);
    if (options.picture_every > 0)  // the animation's last frame
      write_topology_picture(out_dir / stage_name("topology_stage_", last.stage, ".png"), body, scene, marks,
                             "stage " + std::to_string(last.stage) + ", mass ratio " +
                                 std::to_string(last.mass_ratio).substr(0, 5));
  }
  write_pvd(out_dir / "stages.pvd", series);
  write_vtu(out_dir / "final.vtu", body);
  write_history(out_dir / "history.csv", result.history, settings.load_cases);
  write_particles_csv(out_dir / "final_particles.csv", body);
  {
    PlotSeries rel{"relative std", {}, {}, series_colour(0)}, mass{"mass ratio", {}, {}, series_colour(1)};
    for (const StageRecord& r : result.history) {
      rel.x.push_back(r.stage), rel.y.push_back(r.stress.relative_std());
      mass.x.push_back(r.stage), mass.y.push_back(r.mass_ratio);
    }
    PlotOptions po;
    po.title = scene.name + ": relative standard deviation of the von Mises stress, and the mass ratio";
    po.x_label = "stage";
    po.y_label = "std / mean, mass ratio";
    for (const std::string& ext : options.figure_formats)
      write_plot(out_dir / ("relative_std." + ext), {rel, mass}, po);
  }
  const std::string mass_text = "mass ratio " + std::to_string(last.mass_ratio).substr(0, 5);
  const std::string first_case =
      settings.load_cases.size() >= 2 ? ", load case " + settings.load_cases.front().name : std::string();
  for (const std::string& ext : options.figure_formats) {
    write_topology_picture(out_dir / ("topology." + ext), body, scene, marks, "final design, " + mass_text);
    write_deformed_picture(out_dir / ("deformed." + ext), body, scene, marks,
                           "final design deformed" + first_case, options.magnification);
  }
  // The stage pictures as one animation, the final design last, held for two seconds.
  std::vector<std::filesystem::path> frames;
  for (const auto& [stage, vtu] : series) {
    const auto frame = out_dir / stage_name("topology_stage_", int(stage), ".png");
    if (stage != double(last.stage) && std::filesystem::exists(frame)) frames.push_back(frame);
  }
  if (const auto final_frame = out_dir / stage_name("topology_stage_", last.stage, ".png");
      std::filesystem::exists(final_frame))
    frames.push_back(final_frame);
  if (frames.size() >= 2) write_animation(out_dir / "evolution.png", frames, 400, 2000);
  DesignCells cells;
  cells.i.assign(body.particles.i.begin(), body.particles.i.end());
  cells.j.assign(body.particles.j.begin(), body.particles.j.end());
  cells.spacing = body.spacing();
  cells.thickness = scene.material.thickness;
  write_design_files(out_dir, cells, {GeometryFormat::svg, GeometryFormat::dxf, GeometryFormat::stl}, false,
                     scene.name + ": final design");

  const DesignConnectivity connectivity = design_connectivity(body);
  nlohmann::json j = summary_head(scene, outcome.interrupted ? "interrupted" : "finished");
  j["warnings"] = warnings;
  j["stages"] = result.history.size();
  j["mass_ratio"] = last.mass_ratio;
  j["target_mass_ratio"] = settings.rule.target_mass_ratio;
  j["relative_std_initial"] = result.history.front().stress.relative_std();
  j["relative_std_final"] = last.stress.relative_std();
  j["stop_reason"] = result.stop_reason;
  j["design_stage"] = last.stage;  // the stage whose design this is: the best at the target
  j["filter_radius"] = run->filter_radius();
  j["converged"] = result.converged;
  j["rejected_steps"] = result.rejected_steps;
  j["wall_seconds"] = result.wall_seconds;
  j["particles"] = body.size();
  j["spacing"] = body.spacing();
  j["thickness"] = scene.material.thickness;
  j["compliance"] = last.compliance;
  if (!settings.load_cases.empty()) {
    nlohmann::json cases = nlohmann::json::object();
    for (std::size_t c = 0; c < settings.load_cases.size() && c < last.case_compliance.size(); ++c)
      cases[settings.load_cases[c].name] = last.case_compliance[c];
    j["case_compliance"] = cases;  // compliance is their largest
  }
  j["connected"] = connectivity.connected;
  if (!connectivity.connected) j["not_connected"] = connectivity.why;
  nlohmann::json probe_json = nlohmann::json::object();
  for (const Probe& probe : scene.probes) {
    // A probe's particles may have been removed; the probe then averages the survivors.
    const ProbeSelection live{probe.name, particles_in(body, probe.box)};
    if (live.particles.empty()) continue;
    const auto d = probe_displacement(body, live);
    probe_json[probe.name] = {{"displacement", {d[0], d[1]}}, {"particles", live.particles.size()}};
  }
  j["probes"] = probe_json;
  outcome.valid = !outcome.interrupted && result.converged &&
                  std::abs(last.mass_ratio - settings.rule.target_mass_ratio) <= 0.01 &&
                  connectivity.connected;
  j["valid"] = outcome.valid;
  // Where the time went, s: reading the scene and building the body; the stages (solves, rule,
  // compaction) without their files; the stage files; the checkpoints; the final files.
  j["phase_seconds"] = {{"setup", setup_seconds},
                        {"stages", stages_seconds - stage_file_seconds - checkpoint_seconds},
                        {"stage_files", stage_file_seconds},
                        {"checkpoints", checkpoint_seconds},
                        {"final_files", seconds_since(final_start)}};
  write_json(out_dir / "summary.json", j);
  if (log)
    *log << "mpstopo optimize: stopped (" << result.stop_reason << ") after " << result.history.size()
         << " stages, mass ratio " << last.mass_ratio << ", relative std "
         << result.history.front().stress.relative_std() << " -> " << last.stress.relative_std() << ", "
         << result.wall_seconds << " s\n";
  outcome.summary = std::move(j);
  return outcome;
}

}  // namespace

OptimizationOutcome run_optimization(const Scene& scene, const std::filesystem::path& out_dir,
                                     const OptimizationOptions& options, std::ostream* log) {
  return scene.solver.precision == Precision::single_precision ? run_as<float>(scene, out_dir, options, log)
                                                               : run_as<double>(scene, out_dir, options, log);
}

}  // namespace mpstopo
