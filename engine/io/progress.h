// Progress lines of `mpstopo optimize`: one a stage with the elapsed time and an estimate of the
// time left, rewritten in place on a terminal and printed line by line otherwise.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "engine/optimize/optimizer.h"

namespace mpstopo {

enum class Verbosity { quiet, normal, verbose };

class StageProgress {
 public:
  // `terminal`: the log is a terminal, where a stage's line replaces the previous one. Verbose
  // prints every stage on its own line with the solve's detail.
  StageProgress(std::ostream* log, bool terminal, Verbosity verbosity, double target_mass_ratio);
  void stage(const StageRecord& record);
  // Ends the in-place line, so that what follows starts on a line of its own.
  void finish();

  // Seconds left to reach the target mass ratio, from the mass trajectory of the last stages
  // (negative: no estimate, e.g. at the target, where the design settles in an unknown number of
  // stages). Public for the tests.
  static double seconds_left(const std::vector<double>& seconds, const std::vector<double>& mass_ratio,
                             double target);

 private:
  std::ostream* log_;
  bool terminal_;
  Verbosity verbosity_;
  double target_;
  std::vector<double> seconds_, mass_;
  bool line_open_ = false;
};

}  // namespace mpstopo
