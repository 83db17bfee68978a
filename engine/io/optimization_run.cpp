#include "engine/io/optimization_run.h"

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
#include "engine/io/run_summary.h"
#include "engine/io/scene_setup.h"
#include "engine/io/vtk_files.h"
#include "engine/model/conditions.h"
#include "engine/model/connectivity.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/lattice_body.h"
#include "engine/optimize/design_domain.h"
#include "engine/optimize/design_symmetry.h"
#include "engine/optimize/optimizer.h"
#include "engine/optimize/stress_filter.h"
#include "engine/solve/static_solver.h"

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

// The stage files already in the folder of a resumed run, below `stage`: the .pvd lists them.
std::vector<std::pair<double, std::string>> stage_files_before(const std::filesystem::path& dir, int stage) {
  std::vector<std::pair<double, std::string>> series;
  for (int k = 0; k < stage; ++k) {
    const std::string name = stage_name("stage_", k, ".vtu");
    if (std::filesystem::exists(dir / name)) series.push_back({double(k), name});
  }
  return series;
}

// One `mpstopo optimize` run, step by step: prepare, announce, run the stages, write the final
// files, summarise. Dimension 2: the square lattice, 3: the cubic lattice (no outline files there;
// the pictures are the rendered view and its sections).
template <class Real, int Dimension>
class OptimizationRun {
 public:
  using Clock = std::chrono::steady_clock;
  using BodyType = Body<Real, Dimension>;
  static constexpr bool solid = Dimension == 3;

  OptimizationRun(const Scene& scene, const std::filesystem::path& out_dir,
                  const OptimizationOptions& options, std::ostream* log)
      : scene_(scene),
        out_dir_(out_dir),
        options_(options),
        log_(log),
        setup_start_(Clock::now()),
        settings_(optimize_settings_of(scene)),
        body_(build_body<Real, Dimension>(scene)),
        domain_(prepare_domain()),
        progress_(log, options.terminal, options.verbosity, settings_.rule.target_mass_ratio) {}

  // The checkpoint of a resumed run; then (the scene and checkpoint are good) the folder, the
  // warnings and a summary that says "running".
  void prepare() {
    select_probes(scene_, body_);  // every probe must select particles of the full domain
    solver_ = scene_.solver.statics;
    solver_.interrupt = options_.interrupt;
    if (options_.resume) read_checkpoint(out_dir_ / checkpoint_file_name, scene_, body_, resumed_);
    prepare_output_folder(out_dir_, options_.resume);
    warnings_ = scene_warnings(scene_, body_);
    if (const std::size_t odd = DesignSymmetry(settings_.symmetry, domain_).unmatched_cells())
      warnings_.push_back(
          scene_.source + ": [optimize] symmetry: " + std::to_string(odd) +
          " cells of the domain have a mirror image outside it: the design is symmetric only where "
          "the domain is");
    if (const double radius = requested_filter_radius(settings_.rule, domain_, body_.spacing());
        radius > 0 && !StressFilter(domain_, body_.spacing(), radius).active())
      warnings_.push_back(
          scene_.source + ": [optimize] filter_radius: the design's length scale (" + shortest_text(radius) +
          (settings_.rule.filter_radius < 0 ? ", 3/40 of the domain's shorter side" : "") +
          ") is less than 1.5 lattice spacings (" + shortest_text(1.5 * body_.spacing()) +
          "): the lattice cannot hold it, and the rule runs without one, as with filter_radius = 0 "
          "(a finer lattice, or a larger filter_radius, gives one)");
    write_json(out_dir_ / "summary.json", summary_head(scene_, "running", warnings_));
    if (options_.resume) series_ = stage_files_before(out_dir_, resumed_.stage);
    history_ = resumed_.result.history;
  }

  void announce() const {
    log_warnings(log_, warnings_);
    if (log_)
      *log_ << "mpstopo optimize: " << scene_.name << ": " << domain_.structural_cells()
            << " design cells, target mass ratio " << settings_.rule.target_mass_ratio << ", "
            << word_of(scene_.solver.kinematics()) << " kinematics"
            << (options_.resume ? ", resumed at stage " + std::to_string(resumed_.stage) : std::string())
            << "\n";
  }

  // Stage after stage until the optimiser stops or the run is interrupted, a checkpoint between
  // stages; then the design the run ends on.
  void run_stages() {
    const auto observer = [this](const StageRecord& r, const BodyType& design) { stage_files(r, design); };
    if (options_.resume)
      run_.emplace(body_, domain_, settings_, solver_, resumed_, StageObserver<Real, Dimension>(observer));
    else
      run_.emplace(body_, domain_, settings_, solver_, StageObserver<Real, Dimension>(observer));
    const auto interrupted = [&] { return options_.interrupt && options_.interrupt->load(); };
    setup_seconds_ = seconds_since(setup_start_);
    const Clock::time_point stages_start = Clock::now();
    while (!run_->finished() && !interrupted()) {
      run_->apply(run_->plan());
      // Between stages: what a resumed run goes on from.
      if (!run_->finished()) {
        const Clock::time_point checkpoint_start = Clock::now();
        write_checkpoint(out_dir_ / checkpoint_file_name, scene_, body_, run_->state());
        checkpoint_seconds_ += seconds_since(checkpoint_start);
      }
    }
    progress_.finish();
    stages_seconds_ = seconds_since(stages_start);
    result_ = run_->finished() ? run_->result() : run_->state().result;
    if (!run_->finished())
      result_.stop = StopReason::interrupted, result_.stop_reason = stop_word(result_.stop);
    if (result_.history.empty()) {
      // Interrupted before the first stage was planned: the design is the full domain.
      StagePlan first = run_->plan();
      result_.history.push_back(first.record);
    }
    // The design the run ends on: the best at the target (OptimizeResult::design), or for a run
    // that did not finish the last stage's.
    if (!run_->finished()) result_.design = result_.history.back();
  }

  // The final design's files: the stage series, final.vtu, history.csv, final_particles.csv,
  // the figures, the animation and the geometry.
  void write() {
    final_start_ = Clock::now();
    const StageRecord& last = result_.design;
    // The final design in the series at its stage, unless a stage file holds it already: the best
    // design's stage is an earlier one than the last, and the series stays in stage order
    // (ParaView's time).
    const auto at_stage = [&](const std::pair<double, std::string>& e) {
      return e.first == double(last.stage);
    };
    if (std::none_of(series_.begin(), series_.end(), at_stage)) {
      const std::string vtu = stage_name("stage_", last.stage, ".vtu");
      write_vtu(out_dir_ / vtu, body_);
      const std::pair<double, std::string> entry{double(last.stage), vtu};
      series_.insert(std::upper_bound(series_.begin(), series_.end(), entry), entry);
      if (options_.picture_every > 0)  // the animation's last frame
        write_design_picture(out_dir_ / stage_name("topology_stage_", last.stage, ".png"), body_,
                             "stage " + std::to_string(last.stage) + ", mass ratio " +
                                 std::to_string(last.mass_ratio).substr(0, 5));
    }
    write_pvd(out_dir_ / "stages.pvd", series_);
    write_vtu(out_dir_ / "final.vtu", body_);
    write_history(out_dir_ / "history.csv", result_.history, settings_.load_cases);
    write_particles_csv(out_dir_ / "final_particles.csv", body_);
    write_figures();
    write_animation_of_stages();
    DesignCells cells;
    cells.i.assign(body_.particles.i.begin(), body_.particles.i.end());
    cells.j.assign(body_.particles.j.begin(), body_.particles.j.end());
    cells.spacing = body_.spacing();
    if constexpr (solid) {
      cells.k.assign(body_.particles.k.begin(), body_.particles.k.end());
      write_cells_stl(out_dir_ / "design.stl", cells);
      write_smooth_stl(out_dir_ / "design_smooth.stl", cells);
    } else {
      cells.thickness = scene_.material.thickness;
      write_design_files(out_dir_, cells, {GeometryFormat::svg, GeometryFormat::dxf, GeometryFormat::stl},
                         false, scene_.name + ": final design");
    }
  }

  OptimizationOutcome summarise() {
    const StageRecord& last = result_.design;
    const DesignConnectivity connectivity = design_connectivity(body_);
    const bool interrupted = result_.stop == StopReason::interrupted;
    nlohmann::json j = summary_head(scene_, interrupted ? "interrupted" : "finished", warnings_);
    j["dimension"] = Dimension;
    j["stages"] = result_.history.size();
    j["mass_ratio"] = last.mass_ratio;
    j["target_mass_ratio"] = settings_.rule.target_mass_ratio;
    j["relative_std_initial"] = result_.history.front().stress.relative_std();
    j["relative_std_final"] = last.stress.relative_std();
    j["stop_reason"] = result_.stop_reason;
    j["design_stage"] = last.stage;  // the stage whose design this is: the best at the target
    j["filter_radius"] = run_->filter_radius();
    j["converged"] = result_.converged;
    j["rejected_steps"] = result_.rejected_steps;
    j["wall_seconds"] = result_.wall_seconds;
    j["particles"] = body_.size();
    j["spacing"] = body_.spacing();
    if constexpr (!solid) j["thickness"] = scene_.material.thickness;
    j["compliance"] = last.compliance;
    j["deformed_magnification"] = deformed_magnification_;  // of the deformed picture's displacements
    if (!settings_.load_cases.empty()) {
      nlohmann::json cases = nlohmann::json::object();
      for (std::size_t c = 0; c < settings_.load_cases.size() && c < last.case_compliance.size(); ++c)
        cases[settings_.load_cases[c].name] = last.case_compliance[c];
      j["case_compliance"] = cases;  // compliance is their largest
    }
    j["connected"] = connectivity.connected;
    if (!connectivity.connected) j["not_connected"] = connectivity.why;
    // A probe's particles may have been removed; the probe then averages the survivors.
    std::vector<ProbeSelection> live;
    for (const Probe<Dimension>& probe : scene_.template conditions<Dimension>().probes)
      live.push_back({probe.name, particles_in(body_, probe.box)});
    j["probes"] = probes_summary(body_, live);
    OptimizationOutcome outcome;
    outcome.interrupted = interrupted;
    outcome.valid = !interrupted && result_.converged &&
                    std::abs(last.mass_ratio - settings_.rule.target_mass_ratio) <= 0.01 &&
                    connectivity.connected;
    j["valid"] = outcome.valid;
    // Where the time went, s: reading the scene and building the body; the stages (solves, rule,
    // compaction) without their files; the stage files; the checkpoints; the final files.
    j["phase_seconds"] = {{"setup", setup_seconds_},
                          {"stages", stages_seconds_ - stage_file_seconds_ - checkpoint_seconds_},
                          {"stage_files", stage_file_seconds_},
                          {"checkpoints", checkpoint_seconds_},
                          {"final_files", seconds_since(final_start_)}};
    write_json(out_dir_ / "summary.json", j);
    if (log_)
      *log_ << "mpstopo optimize: stopped (" << result_.stop_reason << ") after " << result_.history.size()
            << " stages, mass ratio " << last.mass_ratio << ", relative std "
            << result_.history.front().stress.relative_std() << " -> " << last.stress.relative_std() << ", "
            << result_.wall_seconds << " s\n";
    outcome.summary = std::move(j);
    return outcome;
  }

 private:
  // The load cases on the body, the scene's marks, and the design domain with its frozen cells
  // marked; refuses --resume for several cases.
  DesignDomain prepare_domain() {
    settings_.load_cases = load_cases(scene_, body_);
    if (settings_.load_cases.size() < 2)
      settings_.load_cases.clear();  // one named case is the body's own loads
    if (options_.resume && settings_.load_cases.size() >= 2)
      throw InputError(scene_.source +
                       ": [[load]] case: --resume is not available for a scene with several load "
                       "cases (their equilibria are not in the checkpoint): run it again without --resume");
    if constexpr (solid) {
      DesignDomain domain(body_, settings_.frozen_boxes);
      domain.mark_frozen(body_);
      return domain;
    } else {
      marks_ = scene_marks(scene_, body_);
      DesignDomain domain(body_, settings_.frozen);
      domain.mark_frozen(body_);
      return domain;
    }
  }

  // After each stage: its progress line, its picture and .vtu every picture_every stages, and
  // history.csv.
  void stage_files(const StageRecord& r, const BodyType& design) {
    progress_.stage(r);
    const Clock::time_point files_start = Clock::now();
    if (options_.picture_every > 0 && r.stage % options_.picture_every == 0) {
      write_design_picture(
          out_dir_ / stage_name("topology_stage_", r.stage, ".png"), design,
          "stage " + std::to_string(r.stage) + ", mass ratio " + std::to_string(r.mass_ratio).substr(0, 5));
      const std::string vtu = stage_name("stage_", r.stage, ".vtu");
      write_vtu(out_dir_ / vtu, design);
      series_.push_back({double(r.stage), vtu});
      write_pvd(out_dir_ / "stages.pvd", series_);
    }
    history_.push_back(r);
    write_history(out_dir_ / "history.csv", history_, settings_.load_cases);
    stage_file_seconds_ += seconds_since(files_start);
  }

  // topology, deformed and relative_std in every format asked for.
  void write_figures() {
    const StageRecord& last = result_.design;
    PlotSeries rel{"relative std", {}, {}, series_colour(0)}, mass{"mass ratio", {}, {}, series_colour(1)};
    for (const StageRecord& r : result_.history) {
      rel.x.push_back(r.stage), rel.y.push_back(r.stress.relative_std());
      mass.x.push_back(r.stage), mass.y.push_back(r.mass_ratio);
    }
    PlotOptions po;
    po.title = scene_.name + ": relative standard deviation of the von Mises stress, and the mass ratio";
    po.x_label = "stage";
    po.y_label = "std / mean, mass ratio";
    const std::string mass_text = "mass ratio " + std::to_string(last.mass_ratio).substr(0, 5);
    const std::string first_case =
        settings_.load_cases.size() >= 2 ? ", load case " + settings_.load_cases.front().name : std::string();
    for (const std::string& ext : options_.figure_formats) {
      write_plot(out_dir_ / ("relative_std." + ext), {rel, mass}, po);
      write_design_picture(out_dir_ / ("topology." + ext), body_, "final design, " + mass_text);
      if constexpr (solid) {
        deformed_magnification_ = write_solid_picture(out_dir_ / ("deformed." + ext), body_, scene_,
                                                      "final design deformed", options_.magnification);
        for (int normal = 0; normal < 3; ++normal)
          write_section_picture(out_dir_ / (std::string("section_") + "xyz"[normal] + "." + ext), body_,
                                scene_, normal, "final design, deformed", deformed_magnification_);
      } else {
        deformed_magnification_ =
            write_deformed_picture(out_dir_ / ("deformed." + ext), body_, scene_, marks_,
                                   "final design deformed" + first_case, options_.magnification);
      }
    }
  }

  // A design in its reference configuration: on the square lattice its cells with the domain's
  // removed material, supports and loads; on the cubic lattice the rendered view.
  void write_design_picture(const std::filesystem::path& file, const BodyType& design,
                            const std::string& what) {
    if constexpr (solid)
      write_solid_picture(file, design, scene_, what, 0, false);
    else
      write_topology_picture(file, design, scene_, marks_, what);
  }

  // The stage pictures as one animation, the final design last, held for two seconds.
  void write_animation_of_stages() const {
    const StageRecord& last = result_.design;
    std::vector<std::filesystem::path> frames;
    for (const auto& [stage, vtu] : series_) {
      const auto frame = out_dir_ / stage_name("topology_stage_", int(stage), ".png");
      if (stage != double(last.stage) && std::filesystem::exists(frame)) frames.push_back(frame);
    }
    if (const auto final_frame = out_dir_ / stage_name("topology_stage_", last.stage, ".png");
        std::filesystem::exists(final_frame))
      frames.push_back(final_frame);
    if (frames.size() >= 2) write_animation(out_dir_ / "evolution.png", frames, 400, 2000);
  }

  const Scene& scene_;
  const std::filesystem::path out_dir_;
  const OptimizationOptions& options_;
  std::ostream* log_;
  const Clock::time_point setup_start_;
  OptimizeSettings settings_;
  BodyType body_;
  SceneMarks marks_;
  const DesignDomain domain_;
  StageProgress progress_;
  StaticSettings solver_;
  OptimizerState<Real, Dimension> resumed_;
  std::vector<std::string> warnings_;
  std::vector<std::pair<double, std::string>> series_;  // the stage files the .pvd lists
  std::vector<StageRecord> history_;                    // as history.csv has it during the run
  std::optional<Optimizer<Real, Dimension>> run_;
  OptimizeResult result_;
  double deformed_magnification_ = 0;
  Clock::time_point final_start_;
  double setup_seconds_ = 0, stages_seconds_ = 0, stage_file_seconds_ = 0, checkpoint_seconds_ = 0;
};

}  // namespace

OptimizationOutcome run_optimization(const Scene& scene, const std::filesystem::path& out_dir,
                                     const OptimizationOptions& options, std::ostream* log) {
  const auto steps = [&](auto& run) {
    run.prepare();
    run.announce();
    run.run_stages();
    run.write();
    return run.summarise();
  };
  return with_precision(scene, [&](auto real) {
    if (scene.lattice.dimension == 3) {
      OptimizationRun<decltype(real), 3> run(scene, out_dir, options, log);
      return steps(run);
    }
    OptimizationRun<decltype(real), 2> run(scene, out_dir, options, log);
    return steps(run);
  });
}

}  // namespace mpstopo
