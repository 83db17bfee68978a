// The cantilever of scenes/cantilever.toml built from code, without a scene file: a steel-like
// beam 1 m x 0.1 m, 10 particles through the depth, clamped by two columns at x < 0, 100 kN down
// on the last column, finite kinematics. Prints the mean vertical displacement of the loaded
// column, which `mpstopo simulate scenes/cantilever.toml` reports as probes.tip.displacement[1].
#include <mpstopo/mpstopo.h>

#include <cstdio>

int main() {
  mpstopo::Material material;
  material.young_modulus = 100e9;  // Pa
  material.poisson_ratio = 0.3;
  material.density = 5000.0;  // kg/m^3
  material.thickness = 1.0;   // m
  material.plane = mpstopo::PlaneModel::strain;

  const double spacing = 0.01;  // l0, m
  mpstopo::Body<double, 2> body(material, spacing, 2.0, mpstopo::SurfaceCorrection::directional);
  body.fill({{-0.02, 0.0, 1.0, 0.1}});
  body.rebuild_bonds();
  const mpstopo::Box<2> clamp{-0.02, 0.0, 0.0, 0.1}, tip{0.99, 0.0, 1.0, 0.1};
  mpstopo::fix(body, clamp);  // x, y and rotation
  mpstopo::apply_force(body, tip, {0.0, -1.0e5});

  mpstopo::StaticSettings settings;
  settings.kinematics = mpstopo::Kinematics::finite;
  settings.tolerance = 1e-6;
  const mpstopo::StaticResult result = mpstopo::solve_static(body, settings);
  if (!result.converged) {
    std::fprintf(stderr, "embed_cantilever: the static solve did not converge: %s\n", result.failure.c_str());
    return 1;
  }
  const mpstopo::ProbeSelection loaded{"tip", mpstopo::particles_in(body, tip)};
  std::printf("tip uy = %.9g m\n", mpstopo::probe_displacement(body, loaded)[1]);
  return 0;
}
