// Speed against error: error against resolution, surface correction, kinematics and precision,
// with wall time, on the linear cantilever (against Timoshenko) and the large-deflection
// cantilever (against the elastica). Writes a CSV and plots of wall time against error (PNG:
// PREFIX_linear.png, PREFIX_large_deflection.png); with --write-scenes DIR also the scene of every
// case in double precision and its own kinematics.
//
//   accuracy_sweep [--csv FILE] [--plot PREFIX] [--write-scenes DIR] [--depths 4,8,16,32]
//
// Per case, the configurations are: the case's own kinematics in double precision, with and
// without the surface correction; the same in single precision; and the other kinematics (small
// on the large deflection: what ignoring it costs; finite on the linear beam: what modelling it
// needlessly costs).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/plot.h"
#include "engine/io/scene.h"
#include "engine/io/scene_keys.h"
#include "engine/io/scene_setup.h"
#include "engine/solve/static_solver.h"
#include "tools/reference/beam_theory.h"
#include "tools/reference/elastica.h"

using namespace mpstopo;

namespace {

struct Case {
  std::string name;
  double length, depth;
  Kinematics kinematics;
  double alpha;  // PL^2/EI for the elastica; 0 for the linear cantilever
};

Scene make_scene(const Case& c, int n, SurfaceCorrection correction, Precision precision) {
  Scene s;
  const double l0 = c.depth / n;
  s.name = c.name + "_n" + std::to_string(n);
  s.source = s.name + ".toml";
  s.material = {100e9, 0.3, 5000, 1.0, PlaneModel::strain};
  s.lattice = {l0, 2.0, correction};
  s.domain.shapes = {Box<2>{-2 * l0, 0, c.length, c.depth}};
  SceneConditions<2>& on = s.conditions<2>();
  on.supports = {{{-2 * l0, 0, 0, c.depth}, all_unknowns<2>}};
  const Box<2> last{c.length - l0, 0, c.length, c.depth};
  const double xc = c.length - 0.5 * l0;
  double force = -1e5;
  if (c.alpha > 0) force = -c.alpha * s.material.bending_modulus() * std::pow(c.depth, 3) / 12 / (xc * xc);
  on.loads = {{last, LoadKind::force, {0.0, force}, ""}};
  on.probes = {{"tip", last}};
  s.solver.set_kinematics(c.kinematics);
  s.solver.precision = precision;
  s.solver.statics.tolerance = precision == Precision::single_precision ? 1e-5 : 1e-8;
  return s;
}

// Reference tip displacement (ux, uy) at the loaded column x_c = L - l0/2.
std::array<double, 2> reference_tip(const Case& c, const Scene& s) {
  const double xc = c.length - 0.5 * s.lattice.spacing;
  if (c.alpha > 0) {
    const auto tip = reference::elastica_tip(c.alpha);
    return {tip.horizontal * xc, tip.vertical * xc};
  }
  const reference::BeamSection section{s.material.bending_modulus(), s.material.shear_modulus(), c.depth};
  return {0.0, reference::timoshenko_tip_deflection(section, xc, s.conditions<2>().loads[0].value[1])};
}

std::string toml_of(const Scene& s, const std::string& comment) {
  std::ostringstream o;
  o.precision(12);
  const auto box = [&](const Box<2>& b) {
    std::ostringstream t;
    t.precision(12);
    t << "[" << b.xmin << ", " << b.ymin << ", " << b.xmax << ", " << b.ymax << "]";
    return t.str();
  };
  o << "# " << comment << "\n# Written by tools/accuracy_sweep --write-scenes.\nname = \"" << s.name
    << "\"\n\n"
    << "[material]\nyoung_modulus = " << s.material.young_modulus
    << "\npoisson_ratio = " << s.material.poisson_ratio << "\ndensity = " << s.material.density
    << "\nplane = \"strain\"\n\n"
    << "[lattice]\nspacing = " << s.lattice.spacing << "\nsurface_correction = \""
    << word_of(s.lattice.surface_correction) << "\"\n\n"
    << "[domain]\nboxes = [" << box(std::get<Box<2>>(s.domain.shapes[0])) << "]\n\n"
    << "[[support]]\nbox = " << box(s.conditions<2>().supports[0].box) << "\n\n"
    << "[[load]]\nbox = " << box(s.conditions<2>().loads[0].box) << "\nforce = [0.0, "
    << s.conditions<2>().loads[0].value[1] << "]\n\n"
    << "[[probe]]\nname = \"tip\"\nbox = " << box(s.conditions<2>().probes[0].box) << "\n\n"
    << "[solver]\nkinematics = \"" << word_of(s.solver.kinematics()) << "\"\n"
    << "precision = \"" << word_of(s.solver.precision) << "\"\n"
    << "tolerance = " << s.solver.statics.tolerance << "\n";
  return o.str();
}

struct Row {
  std::string name;
  int depth;
  std::string correction, kinematics, precision;
  std::size_t particles;
  double error_x, error_y, error, wall;  // error: |u - u_ref| / |u_ref| (see run)
  long long iterations;
  bool converged;
};

template <class Real>
Row run(const Case& c, const Scene& s, int n) {
  const auto t0 = std::chrono::steady_clock::now();
  Body<Real, 2> body = build_body<Real>(s);
  const auto probes = select_probes(s, body);
  StaticSettings ss;
  ss.kinematics = s.solver.kinematics();
  ss.tolerance = s.solver.statics.tolerance;
  const StaticResult r = solve_static(body, ss);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto u = probe_displacement(body, probes[0]);
  const auto ref = reference_tip(c, s);
  Row row;
  row.name = c.name;
  row.depth = n;
  row.correction = word_of(s.lattice.surface_correction);
  row.kinematics = word_of(s.solver.kinematics());
  row.precision = word_of(s.solver.precision);
  row.particles = body.size();
  row.error_x = ref[0] != 0 ? u[0] / ref[0] - 1 : 0;
  row.error_y = u[1] / ref[1] - 1;
  // Linear theory gives no horizontal displacement: on the linear beam the error is that of
  // the deflection (finite kinematics' small shortening of the span is not an error of it).
  row.error = ref[0] == 0 ? std::abs(row.error_y)
                          : std::hypot(u[0] - ref[0], u[1] - ref[1]) / std::hypot(ref[0], ref[1]);
  row.wall = wall;
  row.iterations = r.iterations;
  row.converged = r.converged;
  return row;
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoi(item));
  return out;
}

struct Configuration {
  bool other_kinematics;
  Precision precision;
  SurfaceCorrection correction;
};

std::string label(const Row& r) {
  return r.name + ", " + r.kinematics + ", " + r.precision + (r.correction == "none" ? ", uncorrected" : "");
}

// One plot per reference: the linear beam's rows, or the large-deflection ones.
void write_speed_against_error(const std::filesystem::path& file, const std::vector<Row>& rows, bool linear) {
  std::vector<PlotSeries> series;
  for (const Row& r : rows) {
    if ((r.name == "linear_cantilever") != linear || !r.converged || !(r.error > 0)) continue;
    if (series.empty() || series.back().label != label(r))
      series.push_back({label(r), {}, {}, series_colour(series.size())});
    series.back().x.push_back(r.wall);
    series.back().y.push_back(100 * r.error);
  }
  PlotOptions o;
  o.title = linear ? "Linear cantilever (L/H = 10) against Timoshenko: 4 to 32 particles through the depth"
                   : "Large deflection (L/H = 20) against the elastica: 4 to 32 particles through the depth";
  o.x_label = "wall time of the static solve, s";
  o.y_label = "tip displacement error, %";
  o.log_x = o.log_y = true;
  o.width = 1200;
  o.height = 800;
  write_plot(file, series, o);
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv = "accuracy_sweep.csv", plot = "accuracy_sweep", scenes_dir;
  std::vector<int> depths = {4, 8, 16, 32};
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    const auto value = [&] { return k + 1 < argc ? std::string(argv[++k]) : std::string(); };
    if (a == "--csv")
      csv = value();
    else if (a == "--plot")
      plot = value();
    else if (a == "--write-scenes")
      scenes_dir = value();
    else if (a == "--depths")
      depths = parse_list(value());
    else {
      std::fprintf(
          stderr,
          "usage: accuracy_sweep [--csv FILE] [--plot PREFIX] [--write-scenes DIR] [--depths 4,8,16,32]\n");
      return 2;
    }
  }
  const std::vector<Case> cases = {
      {"linear_cantilever", 1.0, 0.1, Kinematics::small, 0},
      {"elastica_1", 1.0, 0.05, Kinematics::finite, 1},
      {"elastica_3", 1.0, 0.05, Kinematics::finite, 3},
  };
  const std::vector<Configuration> configurations = {
      {false, Precision::double_precision, SurfaceCorrection::directional},
      {false, Precision::double_precision, SurfaceCorrection::none},
      {false, Precision::single_precision, SurfaceCorrection::directional},
      {true, Precision::double_precision, SurfaceCorrection::directional},
  };
  std::vector<Row> rows;
  std::printf("%-18s %5s %-12s %-7s %-7s %9s %10s %10s %10s %9s %6s\n", "case", "depth", "correction", "kin",
              "prec", "particles", "err_x %", "err_y %", "err %", "wall s", "iters");
  for (Case c : cases)
    for (const Configuration& config : configurations)
      for (int n : depths) {
        Case run_case = c;
        if (config.other_kinematics)
          run_case.kinematics = c.kinematics == Kinematics::small ? Kinematics::finite : Kinematics::small;
        const Scene s = make_scene(run_case, n, config.correction, config.precision);
        if (!scenes_dir.empty() && config.precision == Precision::double_precision &&
            !config.other_kinematics) {
          std::filesystem::create_directories(scenes_dir);
          const std::string file =
              s.name + (config.correction == SurfaceCorrection::none ? "_uncorrected" : "") + ".toml";
          std::ofstream(std::filesystem::path(scenes_dir) / file) << toml_of(
              s, c.alpha > 0 ? "Large-deflection cantilever, PL^2/EI = " + std::to_string(int(c.alpha)) +
                                   ", against the elastica."
                             : std::string("Linear cantilever against Timoshenko beam theory."));
        }
        const Row r = config.precision == Precision::single_precision ? run<float>(run_case, s, n)
                                                                      : run<double>(run_case, s, n);
        std::printf("%-18s %5d %-12s %-7s %-7s %9zu %10.3f %10.3f %10.3f %9.3f %6lld%s\n", r.name.c_str(),
                    r.depth, r.correction.c_str(), r.kinematics.c_str(), r.precision.c_str(), r.particles,
                    100 * r.error_x, 100 * r.error_y, 100 * r.error, r.wall, r.iterations,
                    r.converged ? "" : "  NOT CONVERGED");
        std::fflush(stdout);
        rows.push_back(r);
      }
  std::ofstream out(csv);
  out << "case,depth_particles,surface_correction,kinematics,precision,particles,"
         "error_x,error_y,error,wall_seconds,iterations,converged\n";
  for (const Row& r : rows)
    out << r.name << ',' << r.depth << ',' << r.correction << ',' << r.kinematics << ',' << r.precision << ','
        << r.particles << ',' << r.error_x << ',' << r.error_y << ',' << r.error << ',' << r.wall << ','
        << r.iterations << ',' << (r.converged ? "true" : "false") << '\n';
  if (!out) {
    std::fprintf(stderr, "accuracy_sweep: cannot write %s\n", csv.c_str());
    return 1;
  }
  try {
    write_speed_against_error(plot + "_linear.png", rows, true);
    write_speed_against_error(plot + "_large_deflection.png", rows, false);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "accuracy_sweep: %s\n", e.what());
    return 1;
  }
  std::printf("wrote %s, %s_linear.png and %s_large_deflection.png\n", csv.c_str(), plot.c_str(),
              plot.c_str());
  return 0;
}
