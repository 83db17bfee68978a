// Dynamic analysis (docs/MODEL.md section 3): symplectic Euler from the current state to end_time,
// sampling the probes every output_interval.
//
// The time step is time_step_factor x the stability limit 2 / omega_max of the body
// (engine/solve/frequencies.h), shortened so that output_interval is a whole number of steps.
// Viscous damping: c = 2 zeta omega_1 on every dof (zeta = the scene's damping ratio,
// omega_1 the body's first natural frequency), which damps the first mode at ratio zeta.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/force_evaluator.h"
#include "engine/model/probe.h"
#include "engine/model/settings_schema.h"

namespace mpstopo {

struct DynamicSettings {
  Kinematics kinematics = Kinematics::finite;
  double end_time = 0;
  double output_interval = 0;
  double time_step_factor = 0.5;
  double damping_ratio = 0;
  KernelPath kernel = KernelPath::simd;
  // Ends the run at the end of the output interval in which it is set (a signal handler's, say);
  // may be null.
  const std::atomic<bool>* interrupt = nullptr;
  // Called after each output interval with the simulated time and the steps so far, if set.
  std::function<void(double time, long long steps)> progress;
};

struct ProbeHistory {
  int components = 2;  // of a displacement: 2 on the square lattice, 3 on the cubic one
  std::vector<double> time;
  // displacement[sample][probe] = {ux, uy, uz}, uz = 0 in 2D
  std::vector<std::vector<std::array<double, 3>>> displacement;
};

struct DynamicResult {
  bool finished = false;     // reached end_time with a finite state
  bool interrupted = false;  // the interrupt flag ended it
  long long steps = 0;
  double time_step = 0;
  double stability_limit = 0;  // 2 / omega_max
  double highest_frequency = 0;
  double lowest_frequency = 0;  // only computed when damping is asked for
  double damping_coefficient = 0;
  double wall_seconds = 0;
  std::string failure;
  ProbeHistory history;
};

// The keys of [solver] that are these settings (engine/model/settings_schema.h). validate throws
// InputError naming the key whose value is out of range, or when output_interval is not in
// (0, end_time]; solve_dynamic calls it first.
const SettingsSchema<DynamicSettings>& dynamic_settings_schema();
void validate(const DynamicSettings& settings);

// On the cubic lattice, finite kinematics integrates the particles' quaternions (taken from the
// rotation vectors at the start) and leaves the rotation vectors of the end state.
template <class Real, int Dimension>
DynamicResult solve_dynamic(Body<Real, Dimension>& body, const DynamicSettings& settings,
                            const std::vector<ProbeSelection>& probes);

}  // namespace mpstopo
