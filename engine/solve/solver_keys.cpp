// The keys of the static and the dynamic solver's settings, declared beside the settings
// (engine/solve/static_solver.h, engine/solve/dynamic_solver.h).
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/solver_policy.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {
namespace {

const std::vector<std::pair<std::string, Kinematics>> kinematics_words{{"finite", Kinematics::finite},
                                                                       {"small", Kinematics::small}};
const char* const kinematics_help = "finite: objective, for large deformation; small: linearised";
const char* const step_factor_help = "the time step as a fraction of the derived stability limit";

// The README's defaults of the policy keys, written from the lattices' policies so that they cannot
// drift from them.
constexpr SolverPolicy square = solver_policy<2>, cubic = solver_policy<3>;

std::string direct_limit_of(int limit) { return limit < 0 ? "never" : shortest_number(limit); }

std::string direct_limit_default() {
  return "2D: " + direct_limit_of(square.direct_below_finite) + " finite, " +
         direct_limit_of(square.direct_below_small) +
         " small; 3D: " + direct_limit_of(cubic.direct_below_finite) + " finite, " +
         direct_limit_of(cubic.direct_below_small) + " small";
}

std::string aggregate_block_default() {
  return shortest_number(square.aggregate_block) + " (3D: " + shortest_number(cubic.large_aggregate_block) +
         " where " + shortest_number(cubic.aggregate_block) + " gives more than " +
         shortest_number(cubic.coarse_direct_limit) + " coarse unknowns)";
}

std::string krylov_limit_default() {
  return "2D: " + shortest_number(square.krylov_limit) + " (" + shortest_number(square.gmres_limit) +
         " for GMRES under the multilevel preconditioner); 3D: " + shortest_number(cubic.krylov_limit);
}

}  // namespace

const SettingsSchema<StaticSettings>& static_settings_schema() {
  using S = StaticSettings;
  static const SettingsSchema<S> schema = [] {
    SettingsSchema<S> s{
        "solver",
        {word_key<S, Kinematics>("kinematics", &S::kinematics, kinematics_words, kinematics_help),
         word_key<S, StaticMethod>(
             "method", &S::method,
             {{"newton", StaticMethod::newton}, {"dynamic_relaxation", StaticMethod::dynamic_relaxation}},
             "static: Newton's method, or dynamic relaxation (the baseline)"),
         word_key<S, LinearSolver>(
             "linear_solver", &S::linear_solver,
             {{"auto", LinearSolver::automatic},
              {"direct", LinearSolver::direct},
              {"matrix_free", LinearSolver::matrix_free},
              {"block_jacobi", LinearSolver::block_jacobi}},
             "static: how Newton's step is solved (auto: direct for small bodies, else Krylov)"),
         number_key("tolerance", &S::tolerance, ValueRange::open(0, 1), "",
                    "static: stop at |residual| <= tolerance x |external force|"),
         number_key("max_iterations", &S::max_iterations, ValueRange::counts(1, 1e15), "",
                    "static: Newton iterations, or dynamic-relaxation steps"),
         number_key("max_seconds", &S::max_seconds, ValueRange::positive(), "s",
                    "static: the wall-clock bound of a solve"),
         number_key("time_step_factor", &S::time_step_factor, ValueRange::open_closed(0, 1), "",
                    step_factor_help)}};
    // The lattice's thresholds (engine/solve/solver_policy.h) a scene may change; unset, the
    // lattice's own (the sentinel -1).
    const auto lattice_default = [](SettingKey<S> k, std::string shown) {
      k.sentinel = -1;
      k.default_text = std::move(shown);
      return k;
    };
    s.keys.push_back(lattice_default(
        number_key("direct_limit", &S::direct_limit, ValueRange::counts(0, 1e9), "",
                   "static, auto: factorise the tangent up to this many free unknowns, Krylov above"),
        direct_limit_default()));
    s.keys.push_back(lattice_default(
        number_key("aggregate_block", &S::aggregate_block, ValueRange::counts(4, 12), "",
                   "static, Krylov: lattice cells an aggregate side of the multilevel preconditioner"),
        aggregate_block_default()));
    s.keys.push_back(lattice_default(number_key("krylov_limit", &S::krylov_limit, ValueRange::counts(1, 1e9),
                                                "", "static: iterations a Krylov solve of a Newton step"),
                                     krylov_limit_default()));
    return s;
  }();
  return schema;
}

const SettingsSchema<DynamicSettings>& dynamic_settings_schema() {
  using D = DynamicSettings;
  static const SettingsSchema<D> schema = [] {
    SettingsSchema<D> s{"solver", {}};
    s.keys.push_back(
        word_key<D, Kinematics>("kinematics", &D::kinematics, kinematics_words, kinematics_help));
    // A static scene need not say them; a dynamic one must give end_time (the reader checks it,
    // and validate for a program's settings).
    SettingKey<D> end_time =
        number_key("end_time", &D::end_time, ValueRange::at_least(0), "s", "dynamic: the time simulated");
    end_time.default_text = "required for a dynamic analysis";
    s.keys.push_back(end_time);
    SettingKey<D> interval = number_key("output_interval", &D::output_interval, ValueRange::at_least(0), "s",
                                        "dynamic: how often the probes are sampled, at most end_time");
    interval.default_text = "end_time / 1000";
    s.keys.push_back(interval);
    s.keys.push_back(number_key("time_step_factor", &D::time_step_factor, ValueRange::open_closed(0, 1), "",
                                step_factor_help));
    s.keys.push_back(number_key("damping", &D::damping_ratio, ValueRange::at_least(0), "",
                                "dynamic: the viscous damping ratio of the first mode"));
    return s;
  }();
  return schema;
}

void validate(const StaticSettings& settings) { static_settings_schema().validate(settings); }

void validate(const DynamicSettings& settings) {
  dynamic_settings_schema().validate(settings);
  if (!(settings.end_time > 0))
    throw InputError("[solver] end_time = " + shortest_number(settings.end_time) +
                     ": expected a positive number (s) for a dynamic analysis");
  if (!(settings.output_interval > 0 && settings.output_interval <= settings.end_time))
    throw InputError("[solver] output_interval = " + shortest_number(settings.output_interval) +
                     ": expected a positive interval no longer than end_time = " +
                     shortest_number(settings.end_time) + " s");
}

std::string word_of(Kinematics kinematics) {
  return static_settings_schema().word("kinematics", int(kinematics));
}
std::string word_of(StaticMethod method) { return static_settings_schema().word("method", int(method)); }
std::string word_of(LinearSolver solver) {
  return static_settings_schema().word("linear_solver", int(solver));
}

}  // namespace mpstopo
