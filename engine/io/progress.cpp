#include "engine/io/progress.h"

#include <cmath>
#include <cstdio>
#include <ostream>

namespace mpstopo {

StageProgress::StageProgress(std::ostream* log, bool terminal, Verbosity verbosity, double target_mass_ratio)
    : log_(verbosity == Verbosity::quiet ? nullptr : log),
      terminal_(terminal && verbosity != Verbosity::verbose),
      verbosity_(verbosity),
      target_(target_mass_ratio) {}

double StageProgress::seconds_left(const std::vector<double>& seconds, const std::vector<double>& mass_ratio,
                                   double target) {
  const std::size_t n = mass_ratio.size();
  if (n < 2) return -1;
  const double to_go = mass_ratio.back() - target;
  // The mass control removes about the same mass a stage until the target: a straight line
  // through the last few stages (the ratio's mean rate over them) extrapolates it.
  const std::size_t from = n > 6 ? n - 6 : 0;
  const double dt = seconds.back() - seconds[from], dm = mass_ratio[from] - mass_ratio.back();
  if (std::abs(to_go) < 1e-3 || !(dt > 0) || !(dm * to_go > 0)) return -1;
  return to_go / (dm / dt);
}

void StageProgress::stage(const StageRecord& r) {
  seconds_.push_back(r.wall_seconds);
  mass_.push_back(r.mass_ratio);
  if (!log_) return;
  const double left = seconds_left(seconds_, mass_, target_);
  char estimate[64];
  if (left >= 0)
    std::snprintf(estimate, sizeof estimate, ", about %.0f s to the target", std::ceil(left));
  else
    std::snprintf(estimate, sizeof estimate, "%s",
                  std::abs(r.mass_ratio - target_) < 1e-2 ? ", at the target" : "");
  char line[320];
  std::snprintf(line, sizeof line, "stage %4d  mass ratio %.4f (target %.3g)  relative std %.4f  %.1f s%s%s",
                r.stage, r.mass_ratio, target_, r.stress.relative_std(), r.wall_seconds, estimate,
                r.converged ? "" : "  NOT CONVERGED");
  std::ostream& out = *log_;
  if (terminal_) {
    out << '\r' << line << "\x1b[K" << std::flush;  // erase what the longer previous line left
    line_open_ = true;
    return;
  }
  out << line << '\n';
  if (verbosity_ == Verbosity::verbose) {
    std::snprintf(line, sizeof line,
                  "           removed %zu, born %zu, rc %.2f; solve: %lld Newton iterations, %lld Krylov "
                  "iterations, %d load steps, residual %.2e, %.3f s\n",
                  r.removed, r.born, r.ca_radius, r.solve_iterations, r.krylov_iterations, r.load_steps,
                  r.residual, r.solve_seconds);
    out << line;
  }
  out << std::flush;
}

void StageProgress::finish() {
  if (log_ && line_open_) *log_ << '\n' << std::flush;
  line_open_ = false;
}

}  // namespace mpstopo
