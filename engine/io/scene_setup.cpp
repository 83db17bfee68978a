#include "engine/io/scene_setup.h"

#include <array>
#include <sstream>

namespace mpstopo {
namespace {

std::string describe(const Box& b) {
  std::ostringstream out;
  out << "box = [" << b.xmin << ", " << b.ymin << ", " << b.xmax << ", " << b.ymax << "]";
  return out.str();
}

}  // namespace

template <class Real>
Body<Real> build_body(const Scene& scene) {
  Body<Real> body(scene.material, scene.lattice.spacing, scene.lattice.influence_radius,
                  scene.lattice.surface_correction);
  body.fill(scene.domain);
  if (body.size() == 0)
    throw InputError(scene.source +
                     ": [domain] boxes: expected boxes that contain at least one "
                     "cell centre at spacing " +
                     std::to_string(scene.lattice.spacing));
  if (body.size() > std::size_t(2'000'000'000))
    throw InputError(scene.source + ": [domain] boxes: too many particles (more than 2e9)");
  body.rebuild_bonds();
  apply_conditions(scene, body);
  return body;
}

template <class Real>
void apply_conditions(const Scene& scene, Body<Real>& body) {
  clear_conditions(body);
  for (std::size_t s = 0; s < scene.supports.size(); ++s) {
    const Support& sup = scene.supports[s];
    if (fix(body, sup.box, sup.fix) == 0)
      throw InputError(scene.source + ": [[support]] #" + std::to_string(s + 1) + " " + describe(sup.box) +
                       ": expected a box that contains particle centres");
  }
  for (std::size_t l = 0; l < scene.loads.size(); ++l) {
    const Load& load = scene.loads[l];
    const std::size_t chosen = load.kind == Load::Kind::force
                                   ? apply_force(body, load.box, load.x, load.y)
                                   : apply_traction(body, load.box, load.x, load.y);
    if (chosen == 0)
      throw InputError(scene.source + ": [[load]] #" + std::to_string(l + 1) + " " + describe(load.box) +
                       ": expected a box that contains particle centres");
  }
}

template <class Real>
std::vector<ProbeSelection> select_probes(const Scene& scene, const Body<Real>& body) {
  std::vector<ProbeSelection> out;
  for (const Probe& probe : scene.probes) {
    auto chosen = particles_in(body, probe.box);
    if (chosen.empty())
      throw InputError(scene.source + ": [[probe]] name = \"" + probe.name + "\" " + describe(probe.box) +
                       ": expected a box that contains particle centres");
    out.push_back({probe.name, std::move(chosen)});
  }
  return out;
}

StaticSettings static_settings(const SolverSettings& solver) {
  StaticSettings s;
  s.kinematics = solver.kinematics;
  s.method = solver.method;
  s.tolerance = solver.tolerance;
  s.max_iterations = solver.max_iterations;
  s.time_step_factor = solver.time_step_factor;
  s.linear_solver = solver.linear_solver;
  return s;
}

DynamicSettings dynamic_settings(const SolverSettings& solver) {
  DynamicSettings d;
  d.kinematics = solver.kinematics;
  d.end_time = solver.end_time;
  d.output_interval = solver.output_interval;
  d.time_step_factor = solver.time_step_factor;
  d.damping_ratio = solver.damping;
  return d;
}

template Body<float> build_body(const Scene&);
template Body<double> build_body(const Scene&);
template void apply_conditions(const Scene&, Body<float>&);
template void apply_conditions(const Scene&, Body<double>&);
template std::vector<ProbeSelection> select_probes(const Scene&, const Body<float>&);
template std::vector<ProbeSelection> select_probes(const Scene&, const Body<double>&);

}  // namespace mpstopo
