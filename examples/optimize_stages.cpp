// A small optimisation run stage by stage from code: a short cantilever (0.3 m x 0.15 m, small
// kinematics) to half its mass, printing each stage's mass ratio as the optimiser plans it.
#include <mpstopo/mpstopo.h>

#include <cstdio>

int main() {
  mpstopo::Material material;
  material.young_modulus = 100e9;
  material.poisson_ratio = 0.3;
  material.density = 5000.0;

  mpstopo::Body<double, 2> body(material, 0.01, 2.0, mpstopo::SurfaceCorrection::directional);
  body.fill({{-0.02, 0.0, 0.3, 0.15}});
  body.rebuild_bonds();
  mpstopo::fix(body, {-0.02, 0.0, 0.0, 0.15});
  mpstopo::apply_force(body, {0.29, 0.07, 0.3, 0.08}, {0.0, -1e5});

  mpstopo::StaticSettings solver;
  solver.kinematics = mpstopo::Kinematics::small;
  mpstopo::OptimizeSettings settings;
  settings.rule.target_mass_ratio = 0.5;
  const mpstopo::DesignDomain domain(body, settings.frozen);  // before the first change

  mpstopo::Optimizer<double> run(body, domain, settings, solver);
  while (!run.finished()) {
    const mpstopo::StagePlan plan = run.plan();
    std::printf("stage %3d  mass ratio %.4f  relative std %.4f  removals %zu  births %zu\n",
                plan.record.stage, plan.record.mass_ratio, plan.record.stress.relative_std(),
                plan.changes.removed(), plan.changes.born.size());
    run.apply(plan);
  }
  const mpstopo::OptimizeResult& result = run.result();
  std::printf("stopped (%s) after %zu stages at mass ratio %.4f, %zu particles\n", result.stop_reason.c_str(),
              result.history.size(), result.history.back().mass_ratio, body.size());
  return result.converged ? 0 : 1;
}
