#include "engine/io/run_summary.h"

#include <mpstopo/version.h>

#include <ostream>

#include "engine/io/scene_keys.h"
#include "engine/model/conditions.h"

namespace mpstopo {

nlohmann::json summary_head(const Scene& scene, const std::string& status,
                            const std::vector<std::string>& warnings) {
  nlohmann::json j;
  j["version"] = version;
  j["status"] = status;
  j["name"] = scene.name;
  j["scene"] = scene.source;
  j["units"] = scene.units == Units::si ? "SI (m, N, Pa)" : "none";
  j["settings"] = settings_json(scene);
  j["warnings"] = warnings;
  return j;
}

template <class Real>
nlohmann::json probes_summary(const Body<Real, 2>& body, const std::vector<ProbeSelection>& probes) {
  nlohmann::json out = nlohmann::json::object();
  for (const ProbeSelection& probe : probes) {
    if (probe.particles.empty()) continue;
    const auto d = probe_displacement(body, probe);
    out[probe.name] = {{"displacement", {d[0], d[1]}}, {"particles", probe.particles.size()}};
  }
  return out;
}

template <class Real>
nlohmann::json probes_summary(const Body<Real, 3>& body, const std::vector<ProbeSelection>& probes) {
  nlohmann::json out = nlohmann::json::object();
  for (const ProbeSelection& probe : probes) {
    if (probe.particles.empty()) continue;
    const auto d = mean_displacement(body, probe.particles);
    out[probe.name] = {{"displacement", {d[0], d[1], d[2]}}, {"particles", probe.particles.size()}};
  }
  return out;
}

void log_warnings(std::ostream* log, const std::vector<std::string>& warnings) {
  if (log)
    for (const std::string& w : warnings) *log << "mpstopo: warning: " << w << '\n';
}

template nlohmann::json probes_summary(const Body<float, 2>&, const std::vector<ProbeSelection>&);
template nlohmann::json probes_summary(const Body<double, 2>&, const std::vector<ProbeSelection>&);
template nlohmann::json probes_summary(const Body<float, 3>&, const std::vector<ProbeSelection>&);
template nlohmann::json probes_summary(const Body<double, 3>&, const std::vector<ProbeSelection>&);

}  // namespace mpstopo
