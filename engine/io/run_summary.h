// What `mpstopo simulate` and `mpstopo optimize` share: the head of summary.json, its probes,
// the warnings on the log, and the choice of float or double ([solver] precision).
#pragma once

#include <chrono>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/scene.h"
#include "engine/model/body.h"
#include "engine/model/probe.h"

namespace mpstopo {

// version, status, name, scene, units, the settings as the run reads them (every key of every
// table, engine/io/scene_keys.h) and the warnings.
nlohmann::json summary_head(const Scene& scene, const std::string& status,
                            const std::vector<std::string>& warnings);

// NAME: {displacement: [ux, uy], particles: N} of each probe that selects a particle.
template <class Real>
nlohmann::json probes_summary(const Body<Real, 2>& body, const std::vector<ProbeSelection>& probes);
template <class Real>
nlohmann::json probes_summary(const Body<Real, 3>& body, const std::vector<ProbeSelection>& probes);

// "mpstopo: warning: ..." a line each; nothing when log is null.
void log_warnings(std::ostream* log, const std::vector<std::string>& warnings);

// run(Real{}) with Real the scene's precision: float or double.
template <class Run>
decltype(auto) with_precision(const Scene& scene, Run&& run) {
  if (scene.solver.precision == Precision::single_precision) return run(float{});
  return run(double{});
}

// Seconds on the steady clock since `start`.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace mpstopo
